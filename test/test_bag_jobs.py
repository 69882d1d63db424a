# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag on two cores (read ahead and written in processes of their own): the one-core bytes."""
import fcntl
from pathlib import Path
import sqlite3

from mcap.reader import make_reader
import pytest
from support.bag_files import read_bag
from test_bag import run, talos_bag
from wbk_ros.bag.input import read_ahead
from wbk_ros.bag.input.messages import BagMessage
from wbk_ros.bag.output import writers
from wbk_ros.bag.run.driver import STORAGES


def files(output) -> dict:
    """Every file of an output bag by name, its metadata included."""
    return {path.name: path.read_bytes() for path in sorted(output.iterdir())}


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_two_jobs_write_the_bytes_of_one(tmp_path, storage):
    bag = talos_bag(tmp_path, storage, count=2300)
    for jobs in ('1', '2'):
        (tmp_path / jobs).mkdir()
        assert run(bag, '-o', tmp_path / jobs / 'out', '--jobs', jobs, '--storage',
                   storage) == 0
    one, two = files(tmp_path / '1' / 'out'), files(tmp_path / '2' / 'out')
    assert list(one) == list(two)
    for name, data in one.items():
        assert data == two[name], name
    written = read_bag(tmp_path / '1' / 'out')
    assert written == read_bag(tmp_path / '2' / 'out')
    assert len(written['/diagnostics']) == 2, 'a second of log time each: the reports compared'


def test_a_damaged_bag_stops_at_the_same_message_on_two_jobs(tmp_path, capsys):
    bag = talos_bag(tmp_path, 'sqlite3', count=100)
    with sqlite3.connect(next(bag.glob('*.db3'))) as connection:
        rows = connection.execute(
            'SELECT m.id FROM messages m JOIN topics t ON m.topic_id = t.id '
            "WHERE t.name = '/joint_states' ORDER BY m.timestamp").fetchall()
        connection.execute("UPDATE messages SET data = X'000100' WHERE id = ?", rows[60])
    lines = []
    for jobs in ('1', '2'):
        assert run(bag, '-o', tmp_path / f'out_{jobs}', '--jobs', jobs) == 2
        lines.append(capsys.readouterr().err.strip())
    assert lines[0] == lines[1] and 'not whole CDR' in lines[0]
    assert read_bag(tmp_path / 'out_1') == read_bag(tmp_path / 'out_2')
    assert len(read_bag(tmp_path / 'out_2')['/wbk/link_poses']) == 60


def test_the_writer_process_writes_every_message_in_order_through_small_slabs(
        tmp_path, monkeypatch):
    monkeypatch.setattr(writers, 'SLAB_BYTES', 4096)
    held = [(1000 + i, bytes([i % 251]) * (i * 37 % 9000 + 1)) for i in range(300)]
    written = {}
    for kind in (writers.LocalWriter, writers.ProcessWriter):
        out = tmp_path / kind.__name__
        writer = kind(out, STORAGES['mcap'])
        connection = writer.add_connection('/blob', 'std_msgs/msg/String')
        for start in range(0, len(held), 70):
            for log_ns, data in held[start:start + 70]:
                writer.put(connection, log_ns, data)
            writer.flush()
        writer.put(connection, 2000, b'the last, held at close')
        writer.close()
        with open(next(out.glob('*.mcap')), 'rb') as stream:
            written[kind] = [(m.log_time, m.data) for _, _, m in
                             make_reader(stream).iter_messages(log_time_order=False)]
    expected = [*held, (2000, b'the last, held at close')]
    assert written[writers.ProcessWriter] == written[writers.LocalWriter] == expected


def test_the_read_ahead_pipe_holds_a_batch_where_the_system_allows(monkeypatch):
    seen = []
    widen = read_ahead._widen
    monkeypatch.setattr(read_ahead, '_widen', lambda pipe: (widen(pipe), seen.append(
        fcntl.fcntl(pipe.fileno(), fcntl.F_GETPIPE_SZ))))
    records = [BagMessage('/joint_states', 'sensor_msgs/msg/JointState', i, bytes(900))
               for i in range(3 * read_ahead.BATCH)]
    assert list(read_ahead.read_ahead(lambda: iter(records))) == records
    allowed = int(Path('/proc/sys/fs/pipe-max-size').read_text())
    assert seen == [max(min(read_ahead.PIPE_BYTES, allowed), 65536)]
