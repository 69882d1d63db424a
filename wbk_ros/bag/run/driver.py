# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""One wbk_bag run: the bag opened, the pipeline set up as the node sets it up, then driven."""

import argparse
import logging
import sys
from typing import Optional

from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import StoragePlugin
from std_msgs.msg import String

from wbk_ros.bag.input.messages import BagDamage, BagError, Record
from wbk_ros.bag.input.read_ahead import read_ahead
from wbk_ros.bag.input.reader import open_bag
from wbk_ros.bag.input.stamp_order import in_stamp_order
from wbk_ros.bag.output.paths import OutputPaths, PathRefused
from wbk_ros.bag.output.sink import BagSink, resolve
from wbk_ros.bag.output.tf import LATCHED, TF_TYPE, TransformWriter
from wbk_ros.bag.output.writers import bag_writer
from wbk_ros.bag.report import run_report as report
from wbk_ros.bag.run import parameters
from wbk_ros.bag.run.events import RunEvents
from wbk_ros.bag.run.progress import progress_bar
from wbk_ros.core import ConfigError, ContactDetection, ModelError, RobotModel
from wbk_ros.core.description import read_description_file
from wbk_ros.pipeline.config.parameters import Config, config_from_values
from wbk_ros.pipeline.encode import outputs
from wbk_ros.pipeline.encode.topic_names import wrench_topic
from wbk_ros.pipeline.health.diagnostics import diagnostics_message, take_snapshot
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import check_fits, DOES_NOT_FIT, InputProcessor
from wbk_ros.wire.diagnostic_cdr import diagnostic_array_cdr

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
INPUT_TYPES = {'joint_states': 'sensor_msgs/msg/JointState', 'odom': 'nav_msgs/msg/Odometry',
               'robot_description': 'std_msgs/msg/String'}
WRENCH_TYPE = 'geometry_msgs/msg/WrenchStamped'
DIAGNOSTICS_PERIOD_NS = 1_000_000_000
"""The node's diagnostics period, in log time."""
EXIT_REFUSED, EXIT_DAMAGED = 1, 2
"""Exit codes: refused before processing; the bag is damaged (output valid up to there)."""


class Refused(Exception):
    """The run cannot start; the text says why in one line."""


class BagRun:
    """Reads the bag in log-time order into an InputProcessor whose Sink is a bag writer."""

    def __init__(self, options: argparse.Namespace, config: Config, bag, topics: dict,
                 paths: OutputPaths, notes: tuple = ()):
        self.options = options
        self.notes = notes
        """What the run chose or ignored for the user, said in its summary."""
        self.bag = bag
        self.topics = topics
        """Role (joint_states, odom, robot_description) -> topic read for it."""
        self.wrenches, self._missing_wrenches = _wrench_topics(options, config, bag.topics())
        """Wrench topic -> its contact frame, under wrench detection."""
        self.paths = paths
        self.writer = bag_writer(paths.staging(), STORAGES[options.storage], options.jobs)
        self.sink = BagSink(self.writer, options.namespace)
        self.processor = InputProcessor(config, self.sink, lambda: self.sink.log_ns,
                                        ThrottledLog(logging.getLogger('wbk_bag')), timed=False)
        self._next_tick: Optional[int] = None
        """Log time of the next publish_rate tick."""
        self.record = (report.RunRecord(config.contact_frames, config.slip_threshold,
                                        config.contact_model.rows, options.csv,
                                        config.odom_timeout)
                       if options.report or options.csv or options.tally else None)
        self.events = RunEvents(self.record, config.contact_model.rows)
        self.processor.add_listener(self.events)
        self._send_diagnostics = self.sink.add(outputs.DIAGNOSTICS)
        self.description_xml = ''
        """The URDF the parameters or --urdf gave, written as /robot_description with --tf."""
        self._description_copy = None
        """The connection the bag's own description is copied on (--tf, inputs not copied)."""
        self._pending_description: Optional[tuple] = None
        """(connection, bytes) of the description to write at the first record's log time."""
        if options.tf > 0:
            self.processor.add_listener(self._transform_writer(options.tf))
        self._node_name = f'{options.namespace.rstrip("/")}/wbk'
        self._next_report: Optional[int] = None
        """Log time of the next /diagnostics report."""
        self.first_ns: Optional[int] = None
        """Log time of the first record read."""

    @classmethod
    def prepare(cls, options: argparse.Namespace) -> 'BagRun':
        """Check options, parameters, bag topics and model before anything is written."""
        values, notes = _values(options)
        config = _config_of(values)
        try:
            paths = OutputPaths(options.input, options.output, options.csv, options.report,
                                options.overwrite)
        except PathRefused as error:
            raise Refused(str(error)) from None
        try:
            bag = open_bag(options.input)
        except BagError as error:
            raise Refused(str(error)) from None
        available = bag.topics()
        if ('contact_detection' not in values
                and _all_wrenches_recorded(options, config, available)):
            values['contact_detection'] = 'wrench'
            config = _config_of(values)
            notes += ('contact_detection: wrench (every contact frame has a wrench topic in the '
                      'bag)',)
        topics = _input_topics(options, config, available)
        model = _model(config, topics, available)
        run = cls(options, config, bag, topics, paths, notes)
        if model is not None:
            run.description_xml = config.robot_description or read_description_file(
                config.urdf_path)
        if model is not None:
            try:
                run.processor.use_model(model)
            except DOES_NOT_FIT as error:
                run.abandon()
                raise Refused(str(error)) from None
        return run

    def process(self) -> Optional[BagDamage]:
        """Feed every input record to the pipeline; the damage that stopped it, if any."""
        handlers = {self.topics['joint_states']: self._joint_state,
                    self.topics['odom']: self._odometry,
                    self.topics['robot_description']: self._description}
        for topic, frame in self.wrenches.items():
            handlers[topic] = self._wrench_handler(frame)
        copies = {} if not self.options.no_copy_inputs else None
        if self.options.tf > 0:
            self._copy_description(copies)
        read = set(handlers) | (set(self.bag.topics()) if self.options.copy_all else set())
        events, write, at = self.events, self.sink.write, self.sink.at
        tick = self._tick_rate if self.processor.config.publish_rate > 0 else None
        progress = self._progress()
        if self.processor.model is not None:
            self._say_missing_wrenches()
        report_diagnostics, next_report = self._report_diagnostics, -2**63
        joint_topic = self.topics['joint_states']

        def ordered():
            return in_stamp_order(self.bag.records(read), joint_topic)
        try:
            for record in read_ahead(ordered) if self.options.jobs > 1 else ordered():
                if tick is not None:
                    tick(record.log_ns)
                if record.log_ns >= next_report:
                    next_report = report_diagnostics(record.log_ns)
                at(record.log_ns)
                if self._pending_description is not None:
                    write(*self._pending_description[:1], record.log_ns,
                          self._pending_description[1])
                    self._pending_description = None
                if copies is not None:
                    connection = copies.get(record.topic)
                    if connection is None:
                        connection = copies[record.topic] = self.sink.connection(
                            record.topic, record.msgtype, self.bag.definition(record.topic))
                    write(connection, record.log_ns, record.data)
                handler = handlers.get(record.topic)
                if handler is not None:
                    handler(record)
                if events.damaged:
                    raise BagDamage(f'{record.topic} at log time {record.log_ns}',
                                    'a message that is not whole CDR of its type')
                if progress is not None:
                    progress.update(record)
        except BagDamage as damage:
            return damage
        finally:
            if progress is not None:
                progress.close()
        return None

    def _copy_description(self, copies: Optional[dict]) -> None:
        """Make sure the output holds /robot_description, for viewers of its /tf."""
        topic = self.topics['robot_description']
        if self.description_xml:
            connection = self.sink.connection(topic, INPUT_TYPES['robot_description'],
                                              qos=(LATCHED,))
            self._pending_description = (connection, serialize_message(
                String(data=self.description_xml)))
        elif copies is None:
            self._description_copy = self.sink.connection(
                topic, INPUT_TYPES['robot_description'], qos=(LATCHED,))

    def _transform_writer(self, rate: float) -> TransformWriter:
        sink = self.sink
        tf = sink.connection('/tf', TF_TYPE)
        static = sink.connection('/tf_static', TF_TYPE, qos=(LATCHED,))
        return TransformWriter(rate, lambda data: sink.write(tf, sink.log_ns, data),
                               lambda data: sink.write(static, sink.log_ns, data),
                               lambda: self.processor.world_frame,
                               lambda: self.processor.state.base_frame)

    def _joint_state(self, record: Record) -> None:
        self.events.joint_states += 1
        self.processor.on_joint_state(record.data, record.log_ns)

    def _report_diagnostics(self, log_ns: int) -> int:
        """
        Write the node's /diagnostics reports due at `log_ns`; return when the next one is.

        A report every second of log time from the first record.
        """
        if self._next_report is None:
            self.first_ns = log_ns
            self._next_report = log_ns + DIAGNOSTICS_PERIOD_NS
        while log_ns >= self._next_report:
            at = self._next_report
            snapshot = take_snapshot(self.processor, DIAGNOSTICS_PERIOD_NS * 1e-9, now_ns=at)
            self.sink.at(at)
            self._send_diagnostics(diagnostic_array_cdr(diagnostics_message(
                snapshot, self._node_name, Time(sec=at // 1_000_000_000,
                                                nanosec=at % 1_000_000_000))))
            self._next_report += DIAGNOSTICS_PERIOD_NS
        return self._next_report

    def _odometry(self, record: Record) -> None:
        self.processor.on_odometry(record.data, record.log_ns)

    def _wrench_handler(self, frame: str):
        on_wrench = self.processor.on_wrench
        return lambda record: on_wrench(frame, record.data, record.log_ns)

    def _description(self, record: Record) -> None:
        if self._description_copy is not None:
            self.sink.write(self._description_copy, record.log_ns, record.data)
        if self.processor.config.robot_description or self.processor.config.urdf_path:
            return
        try:
            xml = deserialize_message(record.data, String).data
        except Exception as error:  # noqa: B902 - rclpy raises several types for bad bytes
            raise BagDamage(f'{record.topic} at log time {record.log_ns}', str(error)) from None
        try:
            model = RobotModel.from_xml(xml, self.processor.config.floating_base)
        except ModelError as error:
            self.processor.refuse_description(str(error))
            return
        try:
            check_fits(model, self.processor.config)
        except DOES_NOT_FIT as error:
            raise Refused(f'the robot_description at log time {record.log_ns} does not fit the '
                          f'parameters: {error}') from None
        self.processor.use_model(model)
        self._say_missing_wrenches()

    def _say_missing_wrenches(self) -> None:
        """Once a model is in use: say which contacts have no wrench in the bag."""
        if self._missing_wrenches:
            logging.getLogger('wbk_bag').warning(
                'the bag has no wrench on %s: those contacts stay unknown',
                ', '.join(self._missing_wrenches))
            self._missing_wrenches = []

    def _tick_rate(self, log_ns: int) -> None:
        """Rate gating in log time: every 1 / publish_rate s since the first record."""
        rate = self.processor.config.publish_rate
        if rate <= 0:
            return
        period = int(round(1e9 / rate))
        if self._next_tick is None:
            self._next_tick = log_ns + period
        while log_ns >= self._next_tick:
            self.sink.at(self._next_tick)
            self.processor.on_rate_tick()
            self._next_tick += period

    def _progress(self):
        """Return the progress bar of this run (none with --quiet)."""
        if self.options.quiet:
            return None
        return progress_bar(self.bag, {*self.topics.values(), *self.wrenches})

    def abandon(self) -> None:
        """Drop the staged output: the run ends without one."""
        self.writer.close()
        if self.record is not None:
            self.record.discard()
        self.paths.abandon()

    def finish(self) -> Optional[str]:
        """
        Close the output (a valid bag in any case), put it in place, write report and summary.

        Return why nothing was written where a non-empty bag gave no update, else None.
        """
        self.sink.flush()
        self.writer.close()
        self.paths.commit()
        if self.record is not None:
            self.record.close()
            if self.options.report:
                report.write_png(self.record, self.options.report)
            if not self.options.quiet:
                for line in report.summary_lines(self.record):
                    print(line)
        events = self.events
        if events.joint_states and not events.updates:
            return f'no update written of {events.joint_states} joint states read: ' + (
                self._why_no_update())
        if not self.options.quiet:
            for note in self.notes:
                print(f'wbk_bag: {note}', file=sys.stderr)
            print(f'wbk_bag: {events.summary()}', file=sys.stderr)
        return None

    def _why_no_update(self) -> str:
        refused = self.events.refused.most_common(1)
        if refused:
            reason, count = refused[0]
            return f'every one refused, mostly {reason} ({count})'
        snapshot = self.processor.snapshot()
        return 'awaiting ' + ('; '.join(snapshot.awaiting) or snapshot.model_problem or
                              'a joint state the model can use')


def _values(options: argparse.Namespace) -> tuple:
    """
    Read the node's parameters from params files, then -p, then --urdf; and what was ignored.

    rclpy's own parameters (`use_sim_time`, `qos_overrides.*`) are accepted and said once:
    offline they mean nothing.
    """
    values = {}
    try:
        for path in options.params_file:
            values.update(parameters.from_params_file(path, options.namespace))
        values.update(parameters.from_assignments(options.assignments))
    except ConfigError as error:
        raise Refused(str(error)) from None
    if options.urdf is not None:
        values['urdf_path'] = str(options.urdf)
    ignored = sorted(name for name in values if parameters.is_rclpy_parameter(name))
    for name in ignored:
        del values[name]
    notes = ((f'{", ".join(ignored)}: no meaning offline, ignored',) if ignored else ())
    return values, notes


def _all_wrenches_recorded(options: argparse.Namespace, config: Config, available: dict) -> bool:
    """Tell whether the bag has a WrenchStamped topic for every contact frame."""
    return bool(config.contact_frames) and all(
        available.get(resolve(wrench_topic(frame), options.namespace, 'wbk')) == WRENCH_TYPE
        for frame in config.contact_frames)


def _config_of(values: dict) -> Config:
    try:
        return config_from_values(values)
    except ConfigError as error:
        raise Refused(str(error)) from None


def _input_topics(options: argparse.Namespace, config: Config, available: dict) -> dict:
    """Return the topics read for each input, checked against what the bag has."""
    topics = {'joint_states': options.joint_states or resolve('joint_states', options.namespace,
                                                              'wbk'),
              'odom': options.odom or resolve('odom', options.namespace, 'wbk'),
              'robot_description': resolve('robot_description', options.namespace, 'wbk')}
    listing = ', '.join(f'{topic} ({kind})' for topic, kind in sorted(available.items()))
    needed = ['joint_states'] + (['odom'] if config.floating_base else [])
    for role in needed:
        if topics[role] not in available:
            raise Refused(f'the bag has no {role} topic "{topics[role]}"; it has: '
                          f'{listing or "no topics"}')
    for role, topic in topics.items():
        if topic in available and available[topic] != INPUT_TYPES[role]:
            raise Refused(f'topic "{topic}" holds {available[topic]}, which wbk_bag cannot read '
                          f'as {role} ({INPUT_TYPES[role]})')
    return topics


def _wrench_topics(options: argparse.Namespace, config: Config, available: dict) -> tuple:
    """Return ({topic: contact frame} of the wrenches read, the wrench topics the bag lacks)."""
    if config.contact_detection is not ContactDetection.WRENCH:
        return {}, []
    topics = {resolve(wrench_topic(frame), options.namespace, 'wbk'): frame
              for frame in config.contact_frames}
    for topic in topics:
        if topic in available and available[topic] != WRENCH_TYPE:
            raise Refused(f'topic "{topic}" holds {available[topic]}, which wbk_bag cannot read '
                          f'as a contact wrench ({WRENCH_TYPE})')
    missing = [topic for topic in topics if topic not in available]
    return {topic: frame for topic, frame in topics.items() if topic in available}, missing


def _model(config: Config, topics: dict, available: dict) -> Optional[RobotModel]:
    """Build the model the parameters give; None when the bag's robot_description will."""
    try:
        if config.robot_description:
            return RobotModel.from_xml(config.robot_description, config.floating_base)
        if config.urdf_path:
            return RobotModel.from_file(config.urdf_path, config.floating_base)
    except ModelError as error:
        raise Refused(str(error)) from None
    if topics['robot_description'] not in available:
        raise Refused(f'no URDF: give --urdf, -p urdf_path:=FILE or -p robot_description:=XML, '
                      f'or record {topics["robot_description"]} in the bag')
    return None


def run_one(options: argparse.Namespace) -> tuple:
    """Run one bag; return (exit code, the line that says why it is not 0, or '', the run)."""
    try:
        run = BagRun.prepare(options)
    except Refused as error:
        return EXIT_REFUSED, str(error), None
    except BagDamage as damage:
        return EXIT_DAMAGED, f'{damage}; no output written', None
    try:
        damage = run.process()
    except Refused as error:
        run.abandon()
        return EXIT_REFUSED, str(error), run
    except BaseException:
        run.abandon()
        raise
    nothing = run.finish()
    if damage is not None:
        return EXIT_DAMAGED, damage.said(), run
    if nothing is not None:
        return EXIT_REFUSED, nothing, run
    return 0, '', run
