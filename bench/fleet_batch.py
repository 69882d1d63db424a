# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Fleet stage: a batch of 8 Talos bags of 10 s (1 kHz) sequentially, with --jobs 2, with --ray.

Each figure is a whole `wbk_bag` process over the batch (Ray's start-up included); peak memory
is the largest process of the batch, for bags of 10 s and of 1 s.
"""

from pathlib import Path
import shutil
import sys
import tempfile

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import offline  # noqa: E402, I100 (after the sys.path set-up)

BAGS = 8


def fleet(folder: Path, seconds: float) -> Path:
    """Write BAGS bags of `seconds` under `folder` (one bag, copied)."""
    first = offline.write_talos_bag(folder / 'robot_0', seconds)
    for i in range(1, BAGS):
        shutil.copytree(first, folder / f'robot_{i}')
    return folder


def batch_command(folder: Path, out: Path, *extra: str) -> list:
    return [str(Path(sys.executable).parent / 'wbk_bag'), str(folder), '-o', str(out), '-p',
            f'contact_frames:={offline.CONTACTS}', '--quiet', '--overwrite', *extra]


def run(seconds: float = 10.0) -> dict:
    """Time the three ways over the same batch; the peak memory of bags 10x shorter."""
    work = Path(tempfile.mkdtemp(prefix='wbk_fleet_'))
    try:
        long, short = fleet(work / 'long', seconds), fleet(work / 'short', seconds / 10)
        out = work / 'out'
        ways = {'sequential': ('--jobs', '1'), 'jobs 2': ('--jobs', '2'),
                'ray local': ('--jobs', '2', '--ray')}
        times = {name: offline.timed_any(batch_command(long, out, *extra))
                 for name, extra in ways.items()}
        peak = offline.peak_rss_mb(batch_command(long, out, '--jobs', '2'))
        peak_short = offline.peak_rss_mb(batch_command(short, out, '--jobs', '2'))
        return {'bags': BAGS, 'bag_seconds': seconds, **{f'{k}_s': v for k, v in times.items()},
                'speedup_jobs_2': times['sequential'] / times['jobs 2'],
                'ray_over_jobs_2': times['ray local'] / times['jobs 2'],
                'peak_worker_mb': peak, 'peak_worker_tenth_mb': peak_short}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def print_result(result: dict) -> None:
    print(f'fleet, {result["bags"]} Talos bags of {result["bag_seconds"]:g} s at 1 kHz, whole '
          f'batch: sequential {result["sequential_s"]:.2f} s, --jobs 2 {result["jobs 2_s"]:.2f} '
          f's ({result["speedup_jobs_2"]:.2f}x faster), --ray local {result["ray local_s"]:.2f} '
          f's ({result["ray_over_jobs_2"]:.2f}x --jobs 2, start-up included)')
    print(f'  peak RSS of the largest process {result["peak_worker_mb"]:.0f} MB, '
          f'{result["peak_worker_tenth_mb"]:.0f} MB for bags a tenth as long')


def main() -> int:
    return offline.stage_main(__doc__.splitlines()[1], run, print_result, 10.0)


if __name__ == '__main__':
    sys.exit(main())
