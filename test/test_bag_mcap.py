# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag on MCAP as converters and cut recordings leave it: order, damage, what is kept."""
import bisect
from pathlib import Path

from mcap.exceptions import EndOfFile, RecordLengthLimitExceeded
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader
import pytest
from support.bag_files import motion, read_bag
from support.mcap_files import CHUNK, data_end, records, write_mcap
from support.robots import robot_urdf, TALOS
from test_bag import run
from wbk_ros.bag.cli import main as wbk_bag
from wbk_ros.bag.input.order import LOG_ORDER_WINDOW
from wbk_ros.core import RobotModel

MODEL = RobotModel.from_file(robot_urdf(TALOS))
URDF = robot_urdf(TALOS).read_text()
UPDATES = 400


@pytest.fixture(scope='module')
def messages():
    return motion(MODEL, UPDATES)


def updates(output: Path) -> int:
    return len(read_bag(output).get('/wbk/link_poses', []))


def opens_everywhere(output: Path) -> None:
    """Require the output to open with rosbags and, file by file, with the mcap library."""
    read_bag(output)
    for file in output.glob('*.mcap'):
        with open(file, 'rb') as stream:
            reader = make_reader(stream)
            assert reader.get_summary() is not None
            for _ in reader.iter_messages():
                pass


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    lines = [line for line in err.splitlines() if line.startswith('wbk_bag:')]
    assert len(lines) <= 1, err
    return lines[0] if lines else ''


@pytest.mark.parametrize('compression', ['zstd', 'lz4', 'none'])
def test_an_mcap_stored_topic_after_topic_gives_every_update(tmp_path, messages, compression):
    bag = write_mcap(tmp_path / 'by_topic.mcap', messages, URDF, by_topic=True,
                     chunk_size=64 << 10, compression=compression)
    assert run(bag, '-o', tmp_path / 'out') == 0
    assert updates(tmp_path / 'out') == UPDATES


def late_beyond(path: Path, window: int) -> int:
    """Messages of a file that a sorted window of `window` releases after a later one."""
    times = []
    with open(path, 'rb') as stream:
        try:
            for record in StreamReader(stream).records:
                if isinstance(record, Message):
                    times.append(record.log_time)
        except (EndOfFile, RecordLengthLimitExceeded):
            pass  # the file ends after its data section: every message was read
    held, late, last = [], 0, None
    for log_ns in times:
        bisect.insort(held, log_ns)
        if len(held) > window:
            released = held.pop(0)
            late += last is not None and released < last
            last = released if last is None else max(last, released)
    return late


def test_a_summary_less_mcap_out_of_order_beyond_the_window_says_so(
        tmp_path, messages, capsys):
    bag = write_mcap(tmp_path / 'cut.mcap', messages, URDF, by_topic=True, summary=False,
                     chunk_size=64 << 10)
    assert wbk_bag([str(bag), '-o', str(tmp_path / 'out')]) == 0
    err = capsys.readouterr().err
    late = late_beyond(bag, LOG_ORDER_WINDOW)
    assert late > 0, 'the file is out of order beyond the window'
    assert err.count('out of log-time order') == 1, err
    assert f'and {late} messages came out of log-time order' in err, err
    written = updates(tmp_path / 'out')
    assert f'wbk_bag: {written} updates written of {UPDATES} joint states read' in err, err
    assert 0 < written < UPDATES


def test_a_file_that_ends_cleanly_after_its_last_chunk_is_no_damage(tmp_path, messages):
    bag = write_mcap(tmp_path / 'no_summary.mcap', messages, URDF, summary=False,
                     chunk_size=64 << 10)
    assert run(bag, '-o', tmp_path / 'out') == 0
    assert updates(tmp_path / 'out') == UPDATES


def cuts(data: bytes) -> list:
    """
    Cut at and inside the first two and the last record of every kind, and near the end.

    A chunk cut is the same cut wherever the chunk falls; the end loses one byte and four.
    """
    points, kinds = set(), {}
    for record in records(data):
        kinds.setdefault(record[1], []).append(record)
    for every in kinds.values():
        for at, _, size in every[:2] + every[-1:]:
            points.update((at, at + size // 2))
    points.update((len(data) - 1, len(data) - 4))
    return sorted(p for p in points if 0 < p < len(data))


@pytest.mark.slow
def test_a_cut_in_any_kind_of_record_exits_0_or_2_in_one_line_with_a_valid_output(
        tmp_path, messages, capsys):
    data = write_mcap(tmp_path / 'whole.mcap', messages[:300], URDF,
                      chunk_size=64 << 10).read_bytes()
    clean = data_end(data)
    for n, cut in enumerate(cuts(data)):
        file = tmp_path / f'cut_{n}.mcap'
        file.write_bytes(data[:cut])
        output = tmp_path / f'out_{n}'
        code = run(file, '-o', output)
        line = one_line(capsys)
        assert code in (0, 2), (cut, code, line)
        if code == 2:
            assert line.startswith(f'wbk_bag: stopped at cut_{n}.mcap') or 'nothing' in line, line
        if output.exists():
            opens_everywhere(output)
        if cut == clean:
            assert code == 0 and updates(output) == 200


@pytest.mark.parametrize('compression', ['zstd', 'none'])
def test_flipped_bytes_in_a_chunk_are_damage_with_a_valid_output(tmp_path, messages, capsys,
                                                                 compression):
    path = write_mcap(tmp_path / 'whole.mcap', messages, URDF, chunk_size=48 << 10,
                      compression=compression)
    data = bytearray(path.read_bytes())
    chunks = [(at, size) for at, opcode, size in records(bytes(data)) if opcode == CHUNK]
    at, size = chunks[len(chunks) // 2]
    for offset in range(at + size // 2, at + size // 2 + 16):
        data[offset] ^= 0xFF
    flipped = tmp_path / 'flipped.mcap'
    flipped.write_bytes(bytes(data))
    assert run(flipped, '-o', tmp_path / 'out') == 2
    line = one_line(capsys)
    assert line.startswith('wbk_bag: stopped at flipped.mcap after ') and 'byte' in line, line
    opens_everywhere(tmp_path / 'out')
    assert 0 < updates(tmp_path / 'out') < UPDATES


@pytest.mark.parametrize('size', ['empty', 'first chunk'])
def test_nothing_readable_is_damage_saying_so(tmp_path, messages, capsys, size):
    data = write_mcap(tmp_path / 'whole.mcap', messages, URDF, chunk_size=48 << 10).read_bytes()
    first = next(at for at, opcode, _ in records(data) if opcode == CHUNK)
    file = tmp_path / 'bad.mcap'
    file.write_bytes(b'' if size == 'empty' else data[:first + 100])
    assert run(file, '-o', tmp_path / 'out') == 2
    line = one_line(capsys)
    assert 'nothing could be read' in line and 'no topics' not in line, line
    assert not (tmp_path / 'out').exists()


def joint_states_before_the_cut(path: Path) -> int:
    """Joint states the mcap library's stream reader yields before the file ends."""
    channels, count = {}, 0
    with open(path, 'rb') as stream:
        try:
            for record in StreamReader(stream).records:
                if isinstance(record, Channel):
                    channels[record.id] = record.topic
                elif isinstance(record, Message) and channels.get(
                        record.channel_id) == '/joint_states':
                    count += 1
        except (EndOfFile, RecordLengthLimitExceeded, ValueError):
            pass
    return count


@pytest.mark.parametrize('jobs', ['1', '2'])
def test_a_crash_cut_mcap_keeps_every_joint_state_before_the_cut(tmp_path, messages, jobs):
    path = write_mcap(tmp_path / 'whole.mcap', messages, URDF, chunk_size=16 << 10,
                      compression='none')
    assert run(path, '-o', tmp_path / 'full', '--jobs', jobs) == 0
    full = read_bag(tmp_path / 'full')['/wbk/link_poses']
    assert len(full) == UPDATES
    data = path.read_bytes()
    chunks = [(at, size) for at, opcode, size in records(data) if opcode == CHUNK]
    at, size = chunks[-3]
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:at + size // 2])
    assert run(cut, '-o', tmp_path / 'partial', '--jobs', jobs) == 2
    partial = read_bag(tmp_path / 'partial')['/wbk/link_poses']
    expected = joint_states_before_the_cut(cut)
    assert 0 < expected < UPDATES
    assert len(partial) == expected and partial == full[:expected]
