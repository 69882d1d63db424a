# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag never destroys an input or leaves a broken output, and checks its paths first."""
import os
from pathlib import Path
import subprocess

import pytest
from support.bag_files import read_bag
from test_bag import run, talos_bag
from wbk_ros.bag.run import driver as bag_run


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert '\n' not in err, err
    return err


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
@pytest.mark.parametrize('where', ['same', 'parent', 'inside'])
def test_an_output_that_is_contains_or_lies_inside_the_input_is_refused(
        tmp_path, capsys, storage, where):
    bag = talos_bag(tmp_path, storage, count=20)
    before = sorted(p.name for p in bag.iterdir())
    output = {'same': bag, 'parent': tmp_path, 'inside': bag / 'kinematics'}[where]
    assert run(bag, '-o', output, '--overwrite') == 1
    assert 'input' in one_line(capsys)
    assert sorted(p.name for p in bag.iterdir()) == before
    assert len(read_bag(bag)['/joint_states']) == 20


def test_overwrite_removes_only_a_previous_output_bag(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    folder = tmp_path / 'notes'
    folder.mkdir()
    (folder / 'thesis.tex').write_text('precious')
    assert run(bag, '-o', folder, '--overwrite') == 1
    assert 'not a bag' in one_line(capsys)
    assert (folder / 'thesis.tex').read_text() == 'precious'
    assert run(bag, '-o', tmp_path / 'out') == 0
    assert run(bag, '-o', tmp_path / 'out', '--overwrite') == 0
    assert len(read_bag(tmp_path / 'out')['/wbk/link_poses']) == 20


def test_a_crash_leaves_no_output_and_the_next_run_is_not_refused(tmp_path, monkeypatch):
    bag = talos_bag(tmp_path, count=20)

    def crash(self, *args):
        raise RuntimeError('power cut')
    monkeypatch.setattr(bag_run.BagRun, 'process', crash)
    with pytest.raises(RuntimeError):
        run(bag, '-o', tmp_path / 'out')
    assert not (tmp_path / 'out').exists()
    assert [p.name for p in tmp_path.iterdir()] == [bag.name]
    monkeypatch.undo()
    assert run(bag, '-o', tmp_path / 'out') == 0
    assert len(read_bag(tmp_path / 'out')['/wbk/link_poses']) == 20


def test_report_and_csv_are_not_overwritten_nor_the_same_file(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    existing = tmp_path / 'numbers.csv'
    existing.write_text('kept')
    args = ('-p', 'contact_frames:=[left_sole_link]')
    assert run(bag, '-o', tmp_path / 'a', '--csv', existing, *args) == 1
    assert 'exists' in one_line(capsys) and existing.read_text() == 'kept'
    same = tmp_path / 'both.png'
    assert run(bag, '-o', tmp_path / 'b', '--csv', same, '--report', same, *args) == 1
    assert 'same file' in one_line(capsys)
    assert not (tmp_path / 'a').exists() and not (tmp_path / 'b').exists()


@pytest.fixture
def locked(tmp_path):
    """Return a folder nobody may write in: a user's 0o500 folder; for root, a read-only mount."""
    folder = tmp_path / 'locked'
    folder.mkdir(mode=0o500)
    if os.geteuid() != 0:
        yield folder
        return
    mounted = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'ro,size=64k', 'tmpfs', str(folder)],
                             capture_output=True, text=True)
    assert mounted.returncode == 0, f'root cannot mount a read-only folder: {mounted.stderr}'
    try:
        yield folder
    finally:
        subprocess.run(['umount', str(folder)], check=True)


def test_unwritable_paths_are_refused_before_processing_even_for_root(tmp_path, locked, capsys):
    bag = talos_bag(tmp_path, count=20)
    assert not os.access(locked, os.W_OK)
    assert run(bag, '-o', tmp_path / 'out', '--report', locked / 'r.png') == 1
    report = locked / 'r.png'
    assert one_line(capsys) == f'wbk_bag: cannot write {report}: {locked} is not writable'
    assert run(bag, '-o', locked / 'out') == 1
    assert one_line(capsys) == f'wbk_bag: cannot write {locked / "out"}: {locked} is not writable'
    assert not (tmp_path / 'out').exists() and not any(locked.iterdir())


def test_unwritable_paths_are_refused_before_processing(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    missing = tmp_path / 'no' / 'such' / 'folder'
    assert run(bag, '-o', tmp_path / 'out', '--report', missing / 'r.png') == 1
    assert 'cannot write' in one_line(capsys) and not (tmp_path / 'out').exists()
    a_file = tmp_path / 'plain_file'
    a_file.write_text('x')
    assert run(bag, '-o', a_file / 'out') == 1
    assert 'cannot write' in one_line(capsys)
    assert Path(a_file).read_text() == 'x'
