# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag touches only what it wrote: every output path judged against the inputs first."""
import hashlib
from pathlib import Path
import subprocess

import pytest
from support.bag_files import motion, read_bag, write_bag
from support.robots import robot_urdf, TALOS
from test_bag import run, talos_bag
from wbk_ros.core import RobotModel

CONTACTS = ('-p', 'contact_frames:=[left_sole_link]')


def digest(folder: Path) -> dict:
    return {path.relative_to(folder): hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(folder.rglob('*')) if path.is_file()}


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert '\n' not in err and 'Traceback' not in err, err
    return err


@pytest.mark.parametrize('flag', ['--csv', '--report'])
@pytest.mark.parametrize('target', ['data file', 'metadata', 'link to a data file'])
def test_a_file_output_naming_a_file_of_the_input_is_refused_whatever_the_flags(
        tmp_path, capsys, flag, target):
    bag = talos_bag(tmp_path, count=20)
    before = digest(bag)
    path = {'data file': next(bag.glob('*.mcap')), 'metadata': bag / 'metadata.yaml',
            'link to a data file': tmp_path / 'link.csv'}[target]
    if target == 'link to a data file':
        path.symlink_to(next(bag.glob('*.mcap')))
    assert run(bag, '-o', tmp_path / 'out', flag, path, '--overwrite', *CONTACTS) == 1
    line = one_line(capsys)
    assert line.startswith(f'wbk_bag: {flag} {path} is, or lies inside, the input'), line
    assert digest(bag) == before and not (tmp_path / 'out').exists()


def test_overwrite_refuses_a_recording_wbk_bag_did_not_write(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    recording = write_bag(tmp_path / 'rec', motion(RobotModel.from_file(robot_urdf(TALOS)), 10),
                          urdf=robot_urdf(TALOS).read_text())
    before = digest(recording)
    assert run(bag, '-o', recording, '--overwrite') == 1
    line = one_line(capsys)
    assert line == (f'wbk_bag: output {recording} is a bag wbk_bag did not write: not removing '
                    'it'), line
    assert digest(recording) == before
    assert run(bag, '-o', tmp_path / 'mine') == 0
    assert run(bag, '-o', tmp_path / 'mine', '--overwrite') == 0, 'its own output is replaced'
    assert len(read_bag(tmp_path / 'mine')['/wbk/link_poses']) == 20


def test_a_batch_whose_outdir_is_one_of_its_inputs_is_refused(tmp_path, capsys):
    first = talos_bag(tmp_path / 'a', count=20)
    second = talos_bag(tmp_path / 'b', count=20)
    before = digest(first)
    assert run(first, second, '-o', first) == 1
    line = one_line(capsys)
    assert line == f'wbk_bag: OUTDIR {first} is, or lies inside, the input {first}', line
    assert digest(first) == before


def test_resume_when_every_bag_is_done_ends_at_once(tmp_path, capsys):
    model, urdf = RobotModel.from_file(robot_urdf(TALOS)), robot_urdf(TALOS).read_text()
    first = write_bag(tmp_path / 'monday', motion(model, 20), urdf=urdf)
    second = write_bag(tmp_path / 'tuesday', motion(model, 20), urdf=urdf)
    assert run(first, second, '-o', tmp_path / 'out') == 0
    capsys.readouterr()
    assert run(first, second, '-o', tmp_path / 'out', '--resume') == 0
    out = capsys.readouterr()
    assert 'Traceback' not in out.err and out.out.count('done before') == 2, out


def test_a_csv_that_is_the_output_and_a_report_that_is_no_png_are_refused_up_front(
        tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    assert run(bag, '-o', tmp_path / 'out', '--csv', tmp_path / 'out', *CONTACTS) == 1
    assert one_line(capsys) == (f'wbk_bag: --csv {tmp_path / "out"} is, or lies inside, the '
                                f'output {tmp_path / "out"}: name a file beside it')
    assert run(bag, '-o', tmp_path / 'out', '--report', tmp_path / 'r.mcap', *CONTACTS) == 1
    assert one_line(capsys) == (f'wbk_bag: --report {tmp_path / "r.mcap"} must end in .png')
    assert [path.name for path in tmp_path.iterdir()] == [bag.name]


@pytest.fixture
def small_disk(tmp_path):
    """Return a folder on a file system of 256 KiB: a disk that fills."""
    folder = tmp_path / 'disk'
    folder.mkdir()
    mounted = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=256k', 'tmpfs', str(folder)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f'no tmpfs to fill here: {mounted.stderr.strip()}')
    try:
        yield folder
    finally:
        subprocess.run(['umount', str(folder)], check=True)


@pytest.mark.parametrize('jobs', ['1', '2'])
@pytest.mark.parametrize('what', ['bag', 'csv'])
def test_a_full_disk_is_one_line_and_leaves_nothing_behind(
        tmp_path, small_disk, capsys, jobs, what):
    bag = talos_bag(tmp_path, count=1500)
    target = ('-o', small_disk / 'out') if what == 'bag' else (
        '-o', tmp_path / 'out', '--csv', small_disk / 'u.csv')
    assert run(bag, *target, '--jobs', jobs, *CONTACTS) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'Traceback' not in err, err
    assert err.startswith(f'wbk_bag: cannot write {small_disk}') and err.endswith(
        'No space left on device'), err
    assert list(small_disk.iterdir()) == [] and not (tmp_path / 'out').exists()


def test_resume_runs_a_failed_bag_again_and_keeps_a_refused_one(tmp_path, capsys):
    import json
    model, urdf = RobotModel.from_file(robot_urdf(TALOS)), robot_urdf(TALOS).read_text()
    write_bag(tmp_path / 'fleet' / 'monday', motion(model, 20), urdf=urdf)
    write_bag(tmp_path / 'fleet' / 'tuesday', motion(model, 20), urdf=urdf)
    write_bag(tmp_path / 'fleet' / 'no_urdf', motion(model, 20))
    out = tmp_path / 'out'
    assert run(tmp_path / 'fleet', '-o', out) == 1
    failed = out / 'monday' / 'summary.json'
    row = json.loads(failed.read_text())
    failed.write_text(json.dumps({**row, 'exit': 1, 'said': 'failed: KeyError: Line2D:kwdoc'}))
    kept = (out / 'no_urdf' / 'summary.json').read_text()
    capsys.readouterr()
    assert run(tmp_path / 'fleet', '-o', out, '--resume') == 1, 'the refused bag stays refused'
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(':')[0] for line in lines if 'done before' not in line] == ['monday']
    assert json.loads(failed.read_text())['exit'] == 0
    assert (out / 'no_urdf' / 'summary.json').read_text() == kept
