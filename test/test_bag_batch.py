# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag over a batch of bags: each output as a single run writes it, a fleet summary, resume."""

import csv
import json
from pathlib import Path
import shutil
import sqlite3

import matplotlib.image
import numpy as np
import pytest
from support.bag_files import motion, write_bag
from support.robots import robot_urdf, TALOS
from test_bag import run
from wbk_ros.bag.batch import bags as batch
from wbk_ros.core import RobotModel

CONTACTS = 'contact_frames:=[left_sole_link, right_sole_link]'


def fleet(root: Path) -> Path:
    """Write four bags under root/fleet: MCAP, sqlite3, one damaged, one refused (no URDF)."""
    model = RobotModel.from_file(robot_urdf(TALOS))
    urdf = robot_urdf(TALOS).read_text()
    folder = root / 'fleet'
    write_bag(folder / 'walk_mcap', motion(model, 1300), 'mcap', urdf=urdf)
    write_bag(folder / 'walk_sqlite', motion(model, 700, seed=2), 'sqlite3', urdf=urdf)
    damaged = write_bag(folder / 'cut_sqlite', motion(model, 300, seed=3), 'sqlite3', urdf=urdf)
    with sqlite3.connect(next(damaged.glob('*.db3'))) as connection:
        rows = connection.execute(
            'SELECT m.id FROM messages m JOIN topics t ON m.topic_id = t.id '
            "WHERE t.name = '/joint_states' ORDER BY m.timestamp").fetchall()
        connection.execute("UPDATE messages SET data = X'000100' WHERE id = ?", rows[120])
    write_bag(folder / 'no_urdf', motion(model, 200), 'mcap', urdf='')
    return folder


@pytest.fixture(scope='module')
def singles(tmp_path_factory):
    """Write the fleet, and run each bag alone: `wbk_bag BAG -o X/bag --report F --csv F`."""
    root = tmp_path_factory.mktemp('batch')
    folder = fleet(root)
    codes = {}
    for bag in sorted(folder.iterdir()):
        out = root / 'single' / bag.name
        out.mkdir(parents=True)
        codes[bag.name] = run(bag, '-o', out / 'bag', '-p', CONTACTS, '--jobs', '1',
                              '--report', out / 'report.png', '--csv', out / 'updates.csv')
    return root, folder, codes


def files(folder: Path) -> dict:
    return {path.relative_to(folder): path.read_bytes()
            for path in sorted(folder.rglob('*')) if path.is_file()}


def check_batch(root: Path, out: Path, codes: dict) -> list:
    """Check each bag's outputs against its single run, and the summary against theirs."""
    for name, code in codes.items():
        single = root / 'single' / name
        if code != 1:
            assert files(single / 'bag') == files(out / name / 'bag'), name
            csv_path = Path(name, 'updates.csv')
            assert (single.parent / csv_path).read_bytes() == (out / csv_path).read_bytes()
            assert (out / name / 'report.png').stat().st_size > 0
        else:
            assert not (out / name / 'bag').exists()
    with open(out / 'summary.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert [row['bag'] for row in rows] == sorted(codes)
    for row in rows:
        assert int(row['exit']) == codes[row['bag']]
        if codes[row['bag']] == 1:
            assert row['robot'] == '' and 'no URDF' in row['said']
            continue
        assert row['robot'] == 'talos'
        updates = list(csv.DictReader(open(root / 'single' / row['bag'] / 'updates.csv')))
        assert int(row['updates']) == len(updates)
        for frame in ('left_sole_link', 'right_sole_link'):
            states = [int(u[f'{frame}.state']) for u in updates]
            times = [int(u['log_time_ns']) for u in updates]
            in_contact = sum((b - a) * 1e-9 for a, b, s in zip(times, times[1:], states) if s)
            assert float(row[f'{frame}.in_contact_s']) == pytest.approx(in_contact, abs=1e-3)
            speeds = [sum(float(u[f'{frame}.{axis}']) ** 2 for axis in ('vx', 'vy', 'vz')) ** 0.5
                      for u in updates if int(u[f'{frame}.state'])]
            assert float(row[f'{frame}.worst_slip_mps']) == pytest.approx(max(speeds))
    failed = [row for row in rows if int(row['exit'])]
    slipping = [row for row in failed if float(row['left_sole_link.worst_slip_mps'] or 0)
                or float(row['right_sole_link.worst_slip_mps'] or 0)]
    assert bars(out / 'summary.png', TAB_RED) == len(slipping) > 0, 'failed bags in red'
    return rows


TAB_RED = (0xD6 / 255, 0x27 / 255, 0x28 / 255)
"""matplotlib's tab:red, the summary's colour of a refused or damaged bag."""


def bars(png: Path, colour: tuple) -> int:
    """Count the separate runs of image columns that hold pixels of `colour`."""
    image = matplotlib.image.imread(png)[:, :, :3]
    columns = np.abs(image - colour).max(axis=2).min(axis=0) < 0.02
    return int(np.count_nonzero(columns[1:] & ~columns[:-1]) + columns[0])


def test_a_folder_of_bags_is_a_batch_and_a_bag_folder_is_not(tmp_path):
    folder = fleet(tmp_path)
    assert batch.is_batch([folder]) and not batch.is_batch([folder / 'walk_mcap'])
    assert [name for name, _ in batch.find_bags([folder], tmp_path / 'out')] == [
        'cut_sqlite', 'no_urdf', 'walk_mcap', 'walk_sqlite']


def test_two_jobs_write_each_bag_as_a_single_run_and_resume_reruns_only_the_missing(
        singles, tmp_path, capsys):
    root, folder, codes = singles
    assert codes == {'cut_sqlite': 2, 'no_urdf': 1, 'walk_mcap': 0, 'walk_sqlite': 0}
    out = tmp_path / 'out'
    assert run(folder, '-o', out, '-p', CONTACTS, '--jobs', '2', '--report', '--csv') == 2
    lines = capsys.readouterr().out.splitlines()
    assert sorted(line.split(':')[0] for line in lines) == sorted(codes)
    check_batch(root, out, codes)
    shutil.rmtree(out / 'walk_sqlite')
    kept = json.loads((out / 'walk_mcap' / 'summary.json').read_text())
    assert run(folder, '-o', out, '-p', CONTACTS, '--jobs', '2', '--report', '--csv',
               '--resume') == 2
    lines = capsys.readouterr().out.splitlines()
    assert [line for line in lines if 'done before' not in line][0].startswith('walk_sqlite:')
    assert json.loads((out / 'walk_mcap' / 'summary.json').read_text()) == kept
    check_batch(root, out, codes)


def test_a_batch_into_a_used_outdir_is_refused_in_one_line(tmp_path, capsys):
    folder = fleet(tmp_path)
    (tmp_path / 'out').mkdir()
    (tmp_path / 'out' / 'notes.txt').write_text('mine')
    assert run(folder / 'walk_mcap', folder / 'walk_sqlite', '-o', tmp_path / 'out') == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'not empty' in err


def test_ray_runs_the_batch_as_local_tasks(singles, tmp_path):
    pytest.importorskip('ray')
    root, folder, codes = singles
    out = tmp_path / 'out'
    assert run(folder, '-o', out, '-p', CONTACTS, '--jobs', '2', '--ray', '--report',
               '--csv') == 2
    check_batch(root, out, codes)


def test_an_outdir_inside_the_folder_of_bags_is_not_taken_for_bags(tmp_path):
    folder = fleet(tmp_path)
    shutil.rmtree(folder / 'cut_sqlite')
    shutil.rmtree(folder / 'no_urdf')
    assert run(folder, '-o', folder / 'out', '-p', CONTACTS, '--jobs', '1') == 0
    assert run(folder, '-o', folder / 'out', '-p', CONTACTS, '--jobs', '1', '--resume') == 0
    with open(folder / 'out' / 'summary.csv') as stream:
        assert [row['bag'] for row in csv.DictReader(stream)] == ['walk_mcap', 'walk_sqlite']


def test_batch_options_in_a_single_run_and_ray_missing_are_said_in_one_line(
        tmp_path, capsys, monkeypatch):
    folder = fleet(tmp_path)
    bag = folder / 'walk_mcap'
    for extra, said in ((('--report',), '--report needs a FILE'),
                        (('--resume',), '--resume is for a batch'),
                        (('--ray',), '--ray is for a batch')):
        assert run(bag, '-o', tmp_path / 'single', *extra) == 1
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and said in err, err
    monkeypatch.setitem(__import__('sys').modules, 'ray', None)
    assert run(folder, '-o', tmp_path / 'out', '-p', CONTACTS, '--ray') == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'pip install -r requirements-ray.txt' in err, err


def test_two_bags_of_one_name_in_a_batch_are_refused_before_anything_runs(tmp_path, capsys):
    model = RobotModel.from_file(robot_urdf(TALOS))
    urdf = robot_urdf(TALOS).read_text()
    first = write_bag(tmp_path / 'monday' / 'walk', motion(model, 50), 'mcap', urdf=urdf)
    second = write_bag(tmp_path / 'tuesday' / 'walk', motion(model, 50), 'mcap', urdf=urdf)
    assert run(tmp_path / 'monday', tmp_path / 'tuesday', '-o', tmp_path / 'out') == 1
    err = capsys.readouterr().err.strip()
    assert err == (f'wbk_bag: two bags are named walk ({first}, {second}): their outputs '
                   'would share OUTDIR/walk'), err
    assert not (tmp_path / 'out').exists()
