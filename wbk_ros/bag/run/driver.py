# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""One wbk_bag run: the bag opened, the pipeline set up as the node sets it up, then driven."""

import logging
import sys
from typing import Optional

from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import StoragePlugin
from std_msgs.msg import String

from wbk_ros.bag.input.messages import BagDamage, BagError, BagMessage
from wbk_ros.bag.input.order import in_stamp_order
from wbk_ros.bag.input.read_ahead import read_ahead
from wbk_ros.bag.input.reader import open_bag
from wbk_ros.bag.output.paths import OutputFailed, OutputPaths, PathRefused
from wbk_ros.bag.output.sink import BagSink
from wbk_ros.bag.output.tf import LATCHED, TF_TYPE, TransformWriter
from wbk_ros.bag.output.writers import bag_writer
from wbk_ros.bag.report import run_report as report
from wbk_ros.bag.run.events import RunEvents
from wbk_ros.bag.run.exits import EXIT_DAMAGED, EXIT_REFUSED
from wbk_ros.bag.run.plan import (
    all_wrenches_recorded, config_of, imu_base_by_itself, input_topics, INPUT_TYPES,
    parameter_values, Refused, start_model, wrench_fallback, wrench_topics)
from wbk_ros.bag.run.progress import progress_bar
from wbk_ros.bag.run.settings import RunSettings
from wbk_ros.core import ModelError
from wbk_ros.core.description import read_description_file
from wbk_ros.pipeline.config.fits import check_fits, DoesNotFit
from wbk_ros.pipeline.config.model_source import description_model
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.pipeline.encode import outputs
from wbk_ros.pipeline.health.diagnostics import diagnostics_message, take_snapshot
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor
from wbk_ros.wire.diagnostic_cdr import diagnostic_array_cdr

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
DIAGNOSTICS_PERIOD_NS = 1_000_000_000
"""The node's diagnostics period, in log time."""
TF_TOPICS = frozenset(('/tf', '/tf_static'))
"""The transform topics --tf writes: an input's own are not copied beside them."""


class BagRun:
    """Reads the bag in log-time order into an InputProcessor whose Sink is a bag writer."""

    def __init__(self, options: RunSettings, config: Config, bag, topics: dict,
                 paths: OutputPaths, notes: tuple = ()):
        self.options = options
        self.notes = notes
        """What the run chose or ignored for the user, said in its summary."""
        self.bag = bag
        self.topics = topics
        """Role (joint_states, odom, robot_description) -> topic read for it."""
        self.wrenches, self._missing_wrenches = wrench_topics(options, config, bag.topics())
        """Wrench topic -> its contact frame, under wrench detection."""
        self.paths = paths
        self.writer = bag_writer(paths.staging(), STORAGES[options.storage], options.jobs)
        self.sink = BagSink(self.writer, options.namespace)
        self.log = ThrottledLog(logging.getLogger('wbk_bag'))
        self.processor = InputProcessor(config, self.sink, lambda: self.sink.log_ns, self.log,
                                        timed=False)
        self._next_tick: Optional[int] = None
        """Log time of the next publish_rate tick."""
        self.tally = (report.RunTally(config.contact_frames, config.slip_threshold,
                                      config.contact_model.rows,
                                      paths.staged_file(options.csv) if options.csv else None,
                                      config.odom_timeout)
                      if options.report or options.csv or options.tally else None)
        self.events = RunEvents(self.tally, config.contact_model.rows)
        self.processor.add_listener(self.events)
        self._send_diagnostics = self.sink.add(outputs.DIAGNOSTICS)
        self.description_xml = ''
        """The URDF the parameters or --urdf gave, written as /robot_description with --tf."""
        self._description_copy = None
        """The connection the bag's own description is copied on (--tf, inputs not copied)."""
        self._pending_description: Optional[tuple] = None
        """(connection, bytes) of the description to write at the first message's log time."""
        if options.tf > 0:
            self.processor.add_listener(self._transform_writer(options.tf))
        self._node_name = f'{options.namespace.rstrip("/")}/wbk'
        self._next_report: Optional[int] = None
        """Log time of the next /diagnostics report."""
        self.first_ns: Optional[int] = None
        """Log time of the first message read."""

    @classmethod
    def prepare(cls, options: RunSettings) -> 'BagRun':
        """Check options, parameters, bag topics and model before anything is written."""
        values, notes = parameter_values(options)
        config = config_of(values)
        try:
            paths = OutputPaths(options.bag, options.output, options.csv, options.report,
                                options.overwrite)
        except PathRefused as error:
            raise Refused(str(error)) from None
        try:
            bag = open_bag(options.bag)
        except BagError as error:
            raise Refused(str(error)) from None
        available = bag.topics()
        values, imu_notes = imu_base_by_itself(options, values, available)
        notes += imu_notes
        config = config_of(values)
        if ('contact_detection' not in values
                and all_wrenches_recorded(options, config, available)):
            values['contact_detection'] = 'wrench'
            config = config_of(values)
            notes += ('contact_detection: wrench (every contact frame has a wrench topic in the '
                      'bag)',)
        elif 'contact_detection' not in values:
            notes += wrench_fallback(options, config, available)
        if options.copy_all and options.tf > 0 and not TF_TOPICS.isdisjoint(available):
            notes += ("the input's /tf and /tf_static are not copied: --tf writes the tree "
                      '(--tf 0 copies them)',)
        topics = input_topics(options, config, available)
        model = start_model(config, topics, available)
        run = cls(options, config, bag, topics, paths, notes)
        if model is not None:
            run.description_xml = config.robot_description or read_description_file(
                config.urdf_path)
            try:
                run.processor.use_model(model)
            except DoesNotFit as error:
                run.abandon()
                raise Refused(str(error)) from None
        return run

    def process(self) -> Optional[BagDamage]:
        """Feed every input message to the pipeline; the damage that stopped it, if any."""
        handlers = {self.topics['joint_states']: self._joint_state,
                    self.topics['robot_description']: self._description}
        if 'odom' in self.topics:
            handlers[self.topics['odom']] = self._odometry
        else:
            handlers[self.topics['imu']] = self._imu
        for topic, frame in self.wrenches.items():
            handlers[topic] = self._wrench_handler(frame)
        copies = {} if not self.options.no_copy_inputs else None
        if self.options.tf > 0:
            self._copy_description(copies)
        read = set(handlers) | (set(self.bag.topics()) if self.options.copy_all else set())
        if self.options.tf > 0:
            read -= TF_TOPICS - set(handlers)
        events, write, at = self.events, self.sink.write, self.sink.at
        tick = self._tick_rate if self.processor.config.publish_rate > 0 else None
        progress = self._progress()
        if self.processor.model is not None:
            self._say_missing_wrenches()
        report_diagnostics, next_report = self._report_diagnostics, -2**63
        joint_topic = self.topics['joint_states']
        failures = self.processor.health.events

        def ordered():
            return in_stamp_order(self.bag.messages(read), joint_topic)
        try:
            for message in read_ahead(ordered) if self.options.jobs > 1 else ordered():
                if tick is not None:
                    tick(message.log_ns)
                if message.log_ns >= next_report:
                    next_report = report_diagnostics(message.log_ns)
                at(message.log_ns)
                if self._pending_description is not None:
                    write(*self._pending_description[:1], message.log_ns,
                          self._pending_description[1])
                    self._pending_description = None
                if copies is not None:
                    connection = copies.get(message.topic)
                    if connection is None:
                        connection = copies[message.topic] = self.sink.connection(
                            message.topic, message.msgtype, self.bag.definition(message.topic),
                            *self.bag.recorded(message.topic))
                    write(connection, message.log_ns, message.data)
                handler = handlers.get(message.topic)
                if handler is not None:
                    handler(message)
                if events.damaged:
                    raise BagDamage(f'{message.topic} at log time {message.log_ns}',
                                    'a message that is not whole CDR of its type')
                if failures.get('internal_error'):
                    raise Refused(f'{self.log.last_error}; no output written')
                if events.write_failure is not None:
                    raise OutputFailed(self.options.csv, events.write_failure)
                if progress is not None:
                    progress.update(message)
        except BagDamage as damage:
            return damage
        except OSError as error:
            raise OutputFailed(self.options.output, error) from None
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
                               lambda: self.processor.world_frame)

    def _joint_state(self, message: BagMessage) -> None:
        self.events.joint_states += 1
        self.processor.on_joint_state(message.data, message.log_ns)

    def _report_diagnostics(self, log_ns: int) -> int:
        """
        Write the node's /diagnostics reports due at `log_ns`; return when the next one is.

        A report every second of log time from the first message.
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

    def _odometry(self, message: BagMessage) -> None:
        self.processor.on_odometry(message.data, message.log_ns)

    def _imu(self, message: BagMessage) -> None:
        self.processor.on_imu(message.data, message.log_ns)

    def _wrench_handler(self, frame: str):
        on_wrench = self.processor.on_wrench
        return lambda message: on_wrench(frame, message.data, message.log_ns)

    def _description(self, message: BagMessage) -> None:
        if self._description_copy is not None:
            self.sink.write(self._description_copy, message.log_ns, message.data)
        if self.processor.config.robot_description or self.processor.config.urdf_path:
            return
        try:
            xml = deserialize_message(message.data, String).data
        except Exception as error:  # noqa: B902 - rclpy raises several types for bad bytes
            raise BagDamage(f'{message.topic} at log time {message.log_ns}', str(error)) from None
        try:
            model = description_model(xml, self.processor.config)
        except ModelError as error:
            self.processor.refuse_description(str(error))
            return
        try:
            check_fits(model, self.processor.config)
        except DoesNotFit as error:
            raise Refused(f'the robot_description at log time {message.log_ns} does not fit the '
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
        """Rate gating in log time: every 1 / publish_rate s since the first message."""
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
        """Drop the staged output: the run ends without one, whatever failed on the way."""
        try:
            self.writer.close()
        except OSError:
            pass  # the output is dropped: why it could not be finished was said
        if self.tally is not None:
            try:
                self.tally.discard()
            except OSError:
                pass
        self.paths.abandon()

    def finish(self) -> Optional[str]:
        """
        Close the output (a valid bag in any case), put it in place, write report and summary.

        Return why nothing was written where a non-empty bag gave no update, else None.
        """
        try:
            self.sink.flush()
            self.writer.close()
        except OSError as error:
            raise OutputFailed(self.options.output, error) from None
        if self.tally is not None:
            try:
                self.tally.close()
            except OSError as error:
                raise OutputFailed(self.options.csv, error) from None
            if self.options.report:
                try:
                    report.write_png(self.tally, self.paths.staged_file(self.options.report))
                except OSError as error:
                    raise OutputFailed(self.options.report, error) from None
        self.paths.commit()
        if self.tally is not None:
            if not self.options.quiet:
                for line in report.summary_lines(self.tally):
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


def run_one(options: RunSettings) -> tuple:
    """Run one bag; return (exit code, the line that says why it is not 0, or '', the run)."""
    try:
        run = BagRun.prepare(options)
    except Refused as error:
        return EXIT_REFUSED, str(error), None
    except BagDamage as damage:
        return EXIT_DAMAGED, f'{damage}; no output written', None
    try:
        damage = run.process()
        nothing = run.finish()
    except (Refused, OutputFailed) as error:
        run.abandon()
        return EXIT_REFUSED, str(error), run
    except BaseException:
        run.abandon()
        raise
    if damage is not None:
        return EXIT_DAMAGED, damage.said(), run
    if nothing is not None:
        return EXIT_REFUSED, nothing, run
    return 0, '', run
