# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Fleet stage: a batch of 8 Talos bags of 10 s (1 kHz) sequentially, with --jobs 2, with --ray.

Each figure is a whole `wbk_bag` process over the batch (Ray's start-up included); peak memory
is the largest process of the batch, for bags of 10 s and of 1 s. Short bags, where the batch's
fixed cost weighs most: four G1 bags of 4 s, --jobs 1 and --jobs 2 interleaved, the median of
the rounds' ratios (target >= 1.6), beside what two CPU-bound processes at once gain.
"""

from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import offline  # noqa: E402, I100 (after the sys.path set-up)

BAGS = 8
G1 = 'g1_description/urdf/g1_29dof_rev_1_0.urdf'
G1_CONTACTS = '[left_ankle_roll_link, right_ankle_roll_link]'
SHORT_BAGS, SHORT_SECONDS, SHORT_ROUNDS = 4, 4.0, 5


def fleet(folder: Path, seconds: float) -> Path:
    """Write BAGS bags of `seconds` under `folder` (one bag, copied)."""
    first = offline.write_talos_bag(folder / 'robot_0', seconds)
    for i in range(1, BAGS):
        shutil.copytree(first, folder / f'robot_{i}')
    return folder


def g1_fleet(folder: Path) -> Path:
    """Write SHORT_BAGS G1 bags of SHORT_SECONDS at 1 kHz under `folder`, each its own motion."""
    from support.bag_files import motion, write_bag
    from support.robots import robot_urdf
    from wbk_ros.core import RobotModel
    urdf = robot_urdf(G1)
    model = RobotModel.from_file(urdf)
    for i in range(SHORT_BAGS):
        write_bag(folder / f'g1_{i}', motion(model, int(SHORT_SECONDS * 1000), seed=i), 'mcap',
                  urdf=urdf.read_text())
    return folder


def batch_command(folder: Path, out: Path, *extra: str,
                  contacts: str = offline.CONTACTS) -> list:
    return [str(Path(sys.executable).parent / 'wbk_bag'), str(folder), '-o', str(out), '-p',
            f'contact_frames:={contacts}', '--quiet', '--overwrite', *extra]


SPIN = [sys.executable, '-c', 'sum(range(20_000_000))']
"""A CPU-bound process of about a second: the machine's own gain from a second core."""


def two_at_once() -> float:
    """Return how much faster two SPIN processes run at once than one after the other."""
    one_by_one = offline.timed(SPIN) + offline.timed(SPIN)
    started = time.perf_counter()
    for process in [subprocess.Popen(SPIN) for _ in range(2)]:
        process.wait()
    return one_by_one / (time.perf_counter() - started)


def short_bags(work: Path) -> dict:
    """Time the G1 batch with one job and with two, and the machine's floor, interleaved."""
    folder, out = g1_fleet(work / 'g1'), work / 'g1_out'
    rounds = [[offline.timed_any(batch_command(folder, out, '--jobs', str(jobs),
                                               contacts=G1_CONTACTS)) for jobs in (1, 2)]
              + [two_at_once()] for _ in range(SHORT_ROUNDS)]
    ratios = [one / two for one, two, _ in rounds]
    return {'bags': SHORT_BAGS, 'bag_seconds': SHORT_SECONDS,
            'jobs_1_s': statistics.median(one for one, _, _ in rounds),
            'jobs_2_s': statistics.median(two for _, two, _ in rounds),
            'speedup_jobs_2': statistics.median(ratios), 'speedups': ratios,
            'machine_two_at_once': statistics.median(floor for _, _, floor in rounds)}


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
                'peak_worker_mb': peak, 'peak_worker_tenth_mb': peak_short,
                'short': short_bags(work)}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def print_result(result: dict) -> None:
    print(f'fleet, {result["bags"]} Talos bags of {result["bag_seconds"]:g} s at 1 kHz, whole '
          f'batch: sequential {result["sequential_s"]:.2f} s, --jobs 2 {result["jobs 2_s"]:.2f} '
          f's ({result["speedup_jobs_2"]:.2f}x faster), --ray local {result["ray local_s"]:.2f} '
          f's ({result["ray_over_jobs_2"]:.2f}x --jobs 2, start-up included)')
    print(f'  peak RSS of the largest process {result["peak_worker_mb"]:.0f} MB, '
          f'{result["peak_worker_tenth_mb"]:.0f} MB for bags a tenth as long')
    short = result['short']
    print(f'  short bags, {short["bags"]} G1 bags of {short["bag_seconds"]:g} s: --jobs 1 '
          f'{short["jobs_1_s"]:.2f} s, --jobs 2 {short["jobs_2_s"]:.2f} s, '
          f'{short["speedup_jobs_2"]:.2f}x faster (median of '
          f'{", ".join(f"{r:.2f}" for r in short["speedups"])}; target >= 1.6); two CPU-bound '
          f'processes at once {short["machine_two_at_once"]:.2f}x faster than one by one')


def main() -> int:
    return offline.stage_main(__doc__.splitlines()[1], run, print_result, 10.0)


if __name__ == '__main__':
    sys.exit(main())
