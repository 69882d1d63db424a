# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Every real robot description: loads and matches an independent model, or one-line refusal."""
from importlib.metadata import files
import math
import xml.etree.ElementTree as ElementTree

import numpy as np
import pinocchio as pin
import pytest
from support.kinematics_reference import expected_twists, placement, random_state
from support.robots import fixture_urdf, robots_dir
from wbk_ros.core import (
    FrameError,
    ModelError,
    RobotModel,
    RobotState,
    WholeBodyKinematics,
)
from wbk_ros.core.description import parse_description
from wbk_ros.core.mimic import MimicCoupling


ROBOTS = sorted(str(p.relative_to(robots_dir())) for p in robots_dir().rglob('*.urdf'))
REFUSED = {
    'alex_description/urdf/alex_psyonic_hands.urdf':
        'joint "Left_index_q2" mimics joint "index_q1", which the URDF does not have',
    'ur_description/urdf/ur3.urdf': 'robot description "" has no <link>',
}
"""The descriptions refused, with the one line each is refused with."""
MUST_LOAD = ('anymal_c_simple_description/urdf/anymal.urdf', 'b1_description/urdf/b1-z1.urdf',
             'z1_description/urdf/z1.urdf', 'so_arm_description/urdf/so100.urdf')


def reference_model(xml: str) -> tuple:
    """Build Pinocchio with mimic=False; read the mimic tags with ElementTree."""
    pin_model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer(), mimic=False)
    tags = {joint.get('name'): (joint.find('mimic').get('joint'),
                                float(joint.find('mimic').get('multiplier', 1.0)),
                                float(joint.find('mimic').get('offset', 0.0)))
            for joint in ElementTree.fromstring(xml.encode()).findall('joint')
            if joint.find('mimic') is not None}
    return pin_model, tags


def joint_value(name: str, values: dict, tags: dict) -> float:
    """Return a joint's value: its own, or its leader's through the mimic tags."""
    if name in tags:
        leader, multiplier, offset = tags[name]
        return multiplier * joint_value(leader, values, tags) + offset
    return values[name]


def reference_state(pin_model, tags, base_q, base_v, positions, velocities) -> tuple:
    """Fill the mimic=False model's q and v: followers from their leaders, v_f = m v_l."""
    q, v = pin.neutral(pin_model), np.zeros(pin_model.nv)
    q[:7], v[:6] = base_q, base_v
    velocity_tags = {name: (leader, m, 0.0) for name, (leader, m, _) in tags.items()}
    for joint_id in range(2, pin_model.njoints):
        joint, name = pin_model.joints[joint_id], pin_model.names[joint_id]
        angle = joint_value(name, positions, tags)
        v[joint.idx_v] = joint_value(name, velocities, velocity_tags)
        if joint.nq == 2:
            q[joint.idx_q:joint.idx_q + 2] = math.cos(angle), math.sin(angle)
        else:
            q[joint.idx_q] = angle
    return q, v


def body_frame(pin_model, name: str) -> int:
    return next(i for i, f in enumerate(pin_model.frames)
                if f.name == name and f.type == pin.FrameType.BODY)


def assert_matches_reference(model: RobotModel, xml: str, seed: int) -> float:
    """Poses and velocities of every link, and the CoM, at a random state against mimic=False."""
    rng = np.random.default_rng(seed)
    state = RobotState(model)
    base = rng.standard_normal(7)
    base[3:] /= np.linalg.norm(base[3:])
    base_v = rng.standard_normal(6)
    positions = dict(zip(model.joint_names, rng.uniform(-1.0, 1.0, len(model.joint_names))))
    velocities = dict(zip(model.joint_names, rng.standard_normal(len(model.joint_names))))
    state.set_base(base[:3], base[3:], base_v[:3], base_v[3:])
    state.set_joints(list(positions), list(positions.values()), list(velocities.values()))
    k = WholeBodyKinematics(model).update(state.q, state.v)
    poses = k.link_poses()

    pin_model, tags = reference_model(xml)
    q, v = reference_state(pin_model, tags, base, base_v, positions, velocities)
    data = pin_model.createData()
    pin.forwardKinematics(pin_model, data, q, v)
    pin.updateFramePlacements(pin_model, data)
    worst = 0.0
    for name, pose in zip(model.link_names, poses):
        frame = body_frame(pin_model, name)
        expected = data.oMf[frame].homogeneous
        worst = max(worst, np.abs(pin.XYZQUATToSE3(pose).homogeneous - expected).max())
        velocity = k.frame_jacobian(name) @ state.v
        expected = pin.getFrameVelocity(pin_model, data, frame,
                                        pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).vector
        worst = max(worst, np.abs(velocity - expected).max())
    if model.mass > 0:
        worst = max(worst, np.abs(k.com() - pin.centerOfMass(pin_model, data, q, v)).max(),
                    np.abs(k.com_velocity() - data.vcom[0]).max())
    assert worst < 1e-9, f'{model.name}: error {worst:.3g} against mimic=False'
    return worst


@pytest.mark.parametrize('relative', ROBOTS)
def test_every_example_robot_loads_and_matches_or_is_refused_in_one_line(relative):
    path = robots_dir() / relative
    try:
        model = RobotModel.from_file(path)
    except ModelError as error:
        assert str(error) == REFUSED.get(relative), f'{relative} refused: {error}'
        assert '\n' not in str(error)
        return
    assert relative not in REFUSED, f'{relative} loads, but the test expects it refused'
    assert_matches_reference(model, path.read_text(encoding='utf-8'), seed=len(relative))


def test_all_example_robots_are_swept_and_the_name_sharing_ones_load():
    marker = '/robots/'
    shipped = sorted(str(file).split(marker, 1)[1] for file in files('example-robot-data')
                     if str(file).endswith('.urdf') and marker in str(file))
    assert shipped and ROBOTS == shipped, 'the sweep covers every URDF the data wheel installs'
    assert set(MUST_LOAD) <= set(ROBOTS) - set(REFUSED)


def test_anymal_names_shared_by_link_and_joint_mean_the_link():
    model = RobotModel.from_file(robots_dir() / MUST_LOAD[0])
    frame = model.pin_model.frames[model.frame_id('LF_HAA')]
    assert (frame.name, frame.type) == ('LF_HAA', pin.FrameType.BODY)
    k = WholeBodyKinematics(model, links=['LF_HAA'], contact_frames=['LF_HAA']).update(
        model.neutral())
    assert k.link_poses().shape == (1, 7)


class TestSharedNames:
    """shared_names.urdf: link and joint "gripper"; fixed joint "tool" by link "tool"."""

    model = RobotModel.from_file(fixture_urdf('shared_names.urdf'))

    def test_a_name_means_the_link_first(self):
        frames = self.model.pin_model.frames
        for name in ('gripper', 'tool'):
            frame = frames[self.model.frame_id(name)]
            assert (frame.name, frame.type) == (name, pin.FrameType.BODY)

    def test_a_name_that_is_no_link_names_its_one_frame(self):
        frame = self.model.pin_model.frames[self.model.frame_id('shoulder')]
        assert frame.type == pin.FrameType.JOINT

    def test_the_link_is_what_the_kinematics_publish(self):
        q = self.model.neutral()
        q[7] = 0.5
        k = WholeBodyKinematics(self.model, links=['tool'], contact_frames=['gripper']).update(q)
        expected = placement(self.model, q, 'tool_tip') * pin.SE3(np.eye(3), np.array(
            [-0.05, -0.02, 0.0]))
        np.testing.assert_allclose(k.link_poses()[0], pin.SE3ToXYZQUAT(expected), atol=1e-12)

    def test_a_name_still_ambiguous_is_refused_listing_the_candidates(self):
        model = RobotModel.from_file(fixture_urdf('shared_names.urdf'))
        parent = model.pin_model.frames[model.frame_id('tool')]
        model.pin_model.addFrame(pin.Frame('shoulder', parent.parentJoint, model.frame_id('tool'),
                                           pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        model = RobotModel(model.pin_model, True)
        with pytest.raises(FrameError, match=r'contact frame "shoulder" is ambiguous .* '
                                             r'joint frame \d+, op_frame frame \d+'):
            model.frame_id('shoulder', 'contact frame')


class TestContinuousMimicsRevolute:
    """roller = -1.5 crank + 0.3, a continuous joint following a revolute one."""

    model = RobotModel.from_file(fixture_urdf('continuous_mimics_revolute.urdf'))

    def test_takes_the_driven_path_with_independent_sizes(self):
        assert self.model.coupling is not None
        assert self.model.joint_names == ('crank', 'wrist')
        assert self.model.mimic_joint_names == ('roller',)
        assert (self.model.nq, self.model.nv) == (7 + 2, 6 + 2)
        assert self.model.pin_model.nv == 6 + 3

    def test_follower_follows_its_leader(self):
        state = RobotState(self.model)
        state.set_joints(['crank', 'wrist', 'roller'], [0.4, 0.1, 9.0])
        full = self.model.full_configuration(state.q)
        roller = self.model.pin_model.joints[self.model.pin_model.getJointId('roller')]
        angle = math.atan2(full[roller.idx_q + 1], full[roller.idx_q])
        assert angle == pytest.approx(-1.5 * 0.4 + 0.3, abs=1e-12)

    @pytest.mark.parametrize('frame', ['LOCAL', 'LOCAL_WORLD_ALIGNED', 'WORLD'])
    def test_jacobians_and_residual_match_finite_differences(self, frame):
        q, v = random_state(self.model, np.random.default_rng(11))
        wbk = WholeBodyKinematics(self.model, contact_frames=['pad'], contact_model='surface',
                                  reference_frame=frame)
        k = wbk.update(q, v)
        jacobian = k.contact_jacobian()
        assert jacobian.shape == (6, self.model.nv)
        for column in range(self.model.nv):
            expected = expected_twists(self.model, q, np.eye(self.model.nv)[column], 'pad')
            np.testing.assert_allclose(jacobian[:, column], expected[frame], atol=1e-7)
        expected = expected_twists(self.model, q, v, 'pad')[frame]
        np.testing.assert_allclose(k.contact_residual(), expected, atol=1e-7)

    def test_poses_match_the_mimic_free_reference(self):
        assert assert_matches_reference(
            self.model, fixture_urdf('continuous_mimics_revolute.urdf').read_text(), 5) < 1e-9


def test_native_and_driven_mimic_give_the_same_numbers():
    xml = fixture_urdf('mimic_joint.urdf').read_text()
    native = RobotModel.from_xml(xml)
    pin_model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer(), mimic=False)
    driven = RobotModel(pin_model, True, MimicCoupling(pin_model, parse_description(xml).mimics))
    assert native.coupling is None and (driven.nq, driven.nv) == (native.nq, native.nv)
    q, v = random_state(native, np.random.default_rng(2))
    results = [WholeBodyKinematics(model, links=native.link_names,
                                   contact_frames=['finger_a', 'finger_b'],
                                   contact_model='surface').update(q, v)
               for model in (native, driven)]
    for query in ('link_poses', 'contact_jacobian', 'contact_residual', 'com', 'com_velocity'):
        np.testing.assert_allclose(getattr(results[0], query)(), getattr(results[1], query)(),
                                   atol=1e-12, err_msg=query)


@pytest.mark.parametrize('xml, line', [
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="f" type="revolute">'
     '<parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
     '<limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="ghost"/></joint></robot>',
     'joint "f" mimics joint "ghost", which the URDF does not have'),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
     '<parent link="a"/><child link="b"/></joint></robot>',
     'Pinocchio cannot build the model: Joint [j] is of type REVOLUTE but it does not specify '
     'limits (The XML stream does not contain a valid URDF model.)'),
    (fixture_urdf('planar_joint.urdf').read_text(),
     'joint "table" is a planar joint with 3 degrees of freedom; sensor_msgs/JointState drives '
     'only revolute, continuous, prismatic joints'),
])
def test_refusals_are_one_line_in_the_urdf_terms(xml, line):
    with pytest.raises(ModelError) as refused:
        RobotModel.from_xml(xml)
    assert str(refused.value) == line


def test_an_undeclared_namespace_prefix_is_read_as_ros_reads_it():
    xml = fixture_urdf('shared_names.urdf').read_text().replace(
        '</robot>', '<gazebo:plugin name="vendor" filename="x.so"><gz:rate>5</gz:rate>'
                    '</gazebo:plugin></robot>')
    model = RobotModel.from_xml(xml)
    assert model.link_names == RobotModel.from_file(fixture_urdf('shared_names.urdf')).link_names


def test_a_file_in_its_declared_encoding_is_read(tmp_path):
    text = fixture_urdf('shared_names.urdf').read_text().replace(
        '<?xml version="1.0"?>', '<?xml version="1.0" encoding="ISO-8859-1"?>').replace(
        'Names shared', 'Noms partag\u00e9s')
    path = tmp_path / 'latin1.urdf'
    path.write_bytes(text.encode('iso-8859-1'))
    assert RobotModel.from_file(path).link_names[-1] == 'tool_tip'
    path.write_bytes(text.replace('ISO-8859-1', 'UTF-8').encode('iso-8859-1'))
    with pytest.raises(ModelError, match='is not valid UTF-8: byte'):
        RobotModel.from_file(path)
