# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The ROS path: colcon build and test, the ros2 run lookup, linters, package.xml, namespaces."""
import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import time

from ament_flake8.main import main_with_errors as flake8_main
from ament_pep257.main import main as pep257_main
from catkin_pkg.package import parse_package
import pytest
import rclpy
from rclpy.context import Context
from support.robots import DEMO_URDF, PACKAGE_DIR
from wbk_ros.core import frame_poses


NESTED = 'WBK_NESTED_COLCON_TEST'
SOURCES = ['wbk_ros', 'test', 'bench', 'setup.py']
LICENSE = re.compile(
    r'^# Copyright \d{4} wbk_ros developers\n# SPDX-License-Identifier: Apache-2.0\n')
C_LICENSE = re.compile(
    r'^/\*\n \* Copyright \d{4} wbk_ros developers\n \* SPDX-License-Identifier: Apache-2.0\n')
ROS_PACKAGES = ['rclpy', 'std_msgs', 'geometry_msgs', 'sensor_msgs', 'nav_msgs', 'diagnostic_msgs',
                'visualization_msgs', 'eigenpy', 'ament_index_python', 'rcl_interfaces',
                'builtin_interfaces']
BAG_KEYS = {'python3-rosbags-pip': 'rosbags', 'python3-mcap-pip': 'mcap',
            'python3-zstandard': 'zstandard', 'python3-lz4': 'lz4',
            'python3-matplotlib': 'matplotlib', 'python3-tqdm': 'tqdm'}
"""wbk_bag's rosdep keys and the module each installs."""
OPTIONAL_KEYS = {'python3-ray-pip': ('ray', '$WBK_BAG_RAY == 1')}
"""Optional rosdep keys: the module each installs, and the condition that asks for it."""
SYSTEM_KEYS = ['pinocchio', 'python3-numpy', 'python3-yaml', 'python3-pytest',
               'python3-hypothesis', 'python3-pytest-xdist', 'ament_flake8', 'ament_pep257']

pytestmark = pytest.mark.skipif(os.environ.get(NESTED) == '1',
                                reason='already inside colcon test')


def python_files():
    for source in SOURCES:
        path = PACKAGE_DIR / source
        yield from ([path] if path.is_file() else sorted(path.rglob('*.py')))


def test_flake8():
    rc, errors = flake8_main(argv=[str(p) for p in python_files()])
    assert rc == 0, '\n'.join(errors)


def test_pep257():
    assert pep257_main(argv=[str(p) for p in python_files()]) == 0


def test_license_headers():
    missing = [str(p) for p in python_files() if not LICENSE.match(p.read_text())]
    c_files = sorted((PACKAGE_DIR / 'wbk_ros').rglob('*.c'))
    missing += [str(p) for p in c_files if not C_LICENSE.match(p.read_text())]
    assert c_files and missing == []


def test_the_compiled_pose_helper_is_built_where_the_tests_run():
    assert frame_poses.compose_poses is not None, 'run `make test` (it builds the extension)'


def test_no_print_in_the_node():
    node_modules = [p for part in ('core', 'wire', 'pipeline', 'node')
                    for p in (PACKAGE_DIR / 'wbk_ros' / part).rglob('*.py')]
    assert [p.name for p in node_modules if re.search(r'\bprint\(', p.read_text())] == []


def test_package_xml_is_format_3_with_real_keys():
    package = parse_package(str(PACKAGE_DIR / 'package.xml'))
    assert package.package_format == 3 and package.name == 'wbk_ros'
    assert package.get_build_type() == 'ament_python'
    exec_keys = {d.name for d in package.exec_depends}
    assert exec_keys == set(ROS_PACKAGES) | {'pinocchio', 'python3-numpy', 'python3-yaml'} | set(
        BAG_KEYS) | set(OPTIONAL_KEYS)
    for name in ROS_PACKAGES + list(BAG_KEYS.values()):
        __import__(name)
    conditions = {d.name: d.condition for d in package.exec_depends}
    for key, (module, condition) in OPTIONAL_KEYS.items():
        assert conditions[key] == condition
        __import__(module)
    assert {d.name for d in package.test_depends} <= set(SYSTEM_KEYS)
    assert {d.name for d in package.build_depends} == {'python3-dev'}, 'headers for the helper'


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build a copy of the package in a fresh colcon workspace."""
    root = tmp_path_factory.mktemp('ws')
    shutil.copytree(PACKAGE_DIR, root / 'src' / 'wbk_ros', ignore=shutil.ignore_patterns(
        '.venv', '.git', 'build', 'install', 'log', '*.egg-info', '__pycache__', '.*cache',
        '*.so'))
    result = colcon(root, 'build')
    assert result.returncode == 0, result.stdout + result.stderr
    return root


def colcon(root: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PATH=f'{Path(sys.executable).parent}:{os.environ["PATH"]}')
    env[NESTED] = '1'
    return subprocess.run(['colcon', *args], cwd=root, env=env, capture_output=True, text=True,
                          timeout=240)


def sourced(root: Path, command: str, timeout: float = 60) -> subprocess.CompletedProcess:
    """Run a shell command after sourcing the workspace's install/setup.bash."""
    env = dict(os.environ, PATH=f'{Path(sys.executable).parent}:{os.environ["PATH"]}')
    return subprocess.run(['bash', '-c', f'source install/setup.bash && {command}'], cwd=root,
                          env=env, capture_output=True, text=True, timeout=timeout)


def test_colcon_install_is_found_the_way_ros2_run_finds_it(workspace):
    lookup = ('python -c "from ament_index_python.packages import get_package_prefix as p, '
              'get_package_share_directory as s; print(p(\'wbk_ros\')); print(s(\'wbk_ros\'))"')
    result = sourced(workspace, lookup)
    assert result.returncode == 0, result.stderr
    prefix, share = result.stdout.split()
    assert Path(share, 'config', 'wbk.yaml').is_file()
    assert Path(share, 'package.xml').is_file()
    for executable in ('wbk_node', 'wbk_demo'):
        path = Path(prefix, 'lib', 'wbk_ros', executable)
        assert path.is_file() and os.access(path, os.X_OK)
    compiled = sourced(workspace, 'python -c "import wbk_ros.core._placements as m; '
                       'print(m.__file__)"')
    assert compiled.returncode == 0, compiled.stderr
    assert compiled.stdout.startswith(prefix), 'the compiled helper is built by colcon'
    started = sourced(workspace, f'{prefix}/lib/wbk_ros/wbk_demo --help')
    assert started.returncode == 0 and '--with-node' in started.stdout
    offline = sourced(workspace, f'{prefix}/lib/wbk_ros/wbk_bag --help')
    assert offline.returncode == 0 and '--report' in offline.stdout
    refused = sourced(workspace, f'{prefix}/lib/wbk_ros/wbk_node --ros-args -p '
                      'reference_frame:=BODY')
    assert refused.returncode == 1 and '"reference_frame"' in refused.stderr


def test_colcon_test_result_counts_the_tests_and_catches_a_failing_one(workspace, tmp_path):
    failing = workspace / 'src' / 'wbk_ros' / 'test' / 'test_zz_failing.py'
    failing.write_text('def test_zz_fails():\n    assert 1 == 2\n')
    try:
        colcon(workspace, 'test', '--packages-select', 'wbk_ros', '--test-result-base',
               str(tmp_path), '--pytest-args', '-k',
               'test_pipeline_topic_names or test_model or test_zz_fails')
        summary = colcon(workspace, 'test-result', '--test-result-base', str(tmp_path))
    finally:
        failing.unlink()
    assert summary.returncode != 0, summary.stdout
    tests = int(re.search(r'(\d+) tests, 0 errors, 1 failure', summary.stdout).group(1))
    assert tests >= 21


class RunningNode:
    """The installed wbk_node in its own process, probed from a node in this process."""

    def __init__(self, root: Path, *ros_args: str):
        command = 'source install/setup.bash && exec install/wbk_ros/lib/wbk_ros/wbk_node "$@"'
        self.process = subprocess.Popen(
            ['bash', '-c', command, 'wbk_node', *ros_args], cwd=root, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True)
        self.log = ''
        deadline = time.monotonic() + 30
        while 'model "' not in self.log and time.monotonic() < deadline:
            self.log += self.process.stderr.readline()
        self.context = Context()
        rclpy.init(context=self.context)
        self.probe = rclpy.create_node('probe', context=self.context)

    def topics(self, wanted: set, timeout: float = 10.0) -> set:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            names = {name for name, _ in self.probe.get_topic_names_and_types()}
            if wanted <= names:
                break
            time.sleep(0.1)
        return names

    def stop(self) -> int:
        self.probe.destroy_node()
        rclpy.shutdown(context=self.context)
        time.sleep(0.3)
        self.process.send_signal(signal.SIGINT)
        return self.process.wait(timeout=20)


def test_installed_params_file_loads_for_node_wbk(workspace):
    share = workspace / 'install' / 'wbk_ros' / 'share' / 'wbk_ros' / 'config'
    node = RunningNode(workspace, '--ros-args', '--params-file', str(share / 'wbk.yaml'),
                       '--params-file', str(share / 'demo.yaml'), '-p', f'urdf_path:={DEMO_URDF}')
    try:
        assert "contacts ['l_sole', 'r_sole']" in node.log
    finally:
        assert node.stop() == 0


def test_namespace_puts_every_topic_under_it(workspace):
    node = RunningNode(workspace, '--ros-args', '-r', '__ns:=/robot1', '-p',
                       f'urdf_path:={DEMO_URDF}', '-p', 'contact_frames:=[l_sole]')
    try:
        wanted = {'/robot1/wbk/link_poses', '/robot1/wbk/link_names', '/robot1/wbk/com',
                  '/robot1/wbk/contact_residual', '/robot1/wbk/contacts/l_sole/twist',
                  '/robot1/joint_states', '/robot1/odom', '/diagnostics'}
        names = node.topics(wanted)
        assert wanted <= names
        assert not {'/joint_states', '/odom', '/wbk/link_poses'} & names
    finally:
        assert node.stop() == 0


def test_remapping_joint_states(workspace):
    node = RunningNode(workspace, '--ros-args', '-r', 'joint_states:=/robot1/joint_states',
                       '-p', f'urdf_path:={DEMO_URDF}')
    try:
        names = node.topics({'/robot1/joint_states', '/wbk/link_poses'})
        assert {'/robot1/joint_states', '/wbk/link_poses', '/odom'} <= names
        assert '/joint_states' not in names
    finally:
        assert node.stop() == 0


@pytest.mark.slow
def test_console_scripts_find_their_files_from_a_plain_pip_install(tmp_path):
    """Install into a folder of its own (--target leaves the environment's install alone)."""
    site = tmp_path / 'target'
    subprocess.run([sys.executable, '-m', 'pip', 'install', '--quiet', '--no-deps',
                    '--no-build-isolation', '--target', str(site), str(PACKAGE_DIR)],
                   check=True, capture_output=True, timeout=300)
    prefix = site
    env = {**os.environ, 'PYTHONPATH': str(site)}
    found = subprocess.run([sys.executable, '-c', 'import wbk_ros; print(wbk_ros.__file__)'],
                           env=env, capture_output=True, text=True, check=True, cwd=tmp_path)
    assert found.stdout.startswith(str(site)), found.stdout
    result = subprocess.run([str(prefix / 'bin' / 'wbk_demo'), '--record', 'demo_bag',
                             '--duration', '0.2'], env=env, cwd=tmp_path, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / 'demo_bag' / 'metadata.yaml').is_file()
