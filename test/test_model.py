# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The loader: names, sizes, mimic joints, and every way a description is refused."""
import pytest
from support.robots import DEMO_URDF, fixture_urdf
from wbk_ros.core import FrameError, ModelError, RobotModel


def test_closed_form_names_and_sizes():
    model = RobotModel.from_file(fixture_urdf('closed_form.urdf'))
    assert model.root_link == 'base_link'
    assert model.link_names == ('base_link', 'imu', 'link1', 'link2', 'link3', 'tip')
    assert model.joint_names == ('j_rev', 'j_pri', 'j_cont')
    assert (model.nq, model.nv) == (7 + 1 + 1 + 2, 6 + 3)


def test_fixed_base_has_no_free_flyer():
    model = RobotModel.from_file(fixture_urdf('closed_form.urdf'), floating_base=False)
    assert (model.nq, model.nv) == (4, 3)


def test_mimic_follower_takes_no_coordinates_even_when_its_name_sorts_first():
    model = RobotModel.from_file(fixture_urdf('mimic_joint.urdf'))
    assert model.joint_names == ('wrist', 'leader')
    assert model.mimic_joint_names == ('a_follower',)
    assert (model.nq, model.nv) == (9, 8)
    assert model.pin_model.existJointName('a_follower')


def test_talos_mimic_grippers(talos):
    assert len(talos.link_names) == 60
    assert len(talos.mimic_joint_names) == 12
    assert talos.nv == 6 + len(talos.joint_names)


@pytest.mark.parametrize('xml, words', [
    ('', 'empty'),
    ('   \n', 'empty'),
    ('<robot name="x"><link name="a"></robot>', 'not well-formed'),
    ('<robot name="x"></robot>', 'no <link>'),
    ('<sdf version="1.6"><link name="a"/></sdf>', '<sdf>'),
    ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa">]><robot name="x"><link name="&a;"/>'
     '</robot>', 'entities'),
    ('<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
     '<parent link="a"/><child link="missing"/></joint></robot>', 'Pinocchio'),
])
def test_bad_descriptions_raise_model_error_naming_the_problem(xml, words):
    with pytest.raises(ModelError, match=words):
        RobotModel.from_xml(xml)


def test_oversized_description_is_refused():
    with pytest.raises(ModelError, match='limit'):
        RobotModel.from_xml('<robot name="x"><link name="a"/>' + ' ' * (11 << 20) + '</robot>')


def test_missing_file():
    with pytest.raises(ModelError, match='not found'):
        RobotModel.from_file('/nonexistent/robot.urdf')


def test_base_frame_must_be_fixed_to_the_root():
    model = RobotModel.from_file(DEMO_URDF)
    assert model.root_from_frame('imu_link').translation.tolist() == [0.05, 0.0, 0.03]
    with pytest.raises(FrameError, match='moved by joint "l_hip_yaw"'):
        model.root_from_frame('l_hip_yaw_link')
    with pytest.raises(FrameError, match='"nope" not found'):
        model.frame_id('nope')
