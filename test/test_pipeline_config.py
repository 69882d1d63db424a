# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The parameter specs and the defaults file that documents them."""
from support.robots import PACKAGE_DIR
from wbk_ros.pipeline.config.parameters import SPECS
import yaml


def test_config_wbk_yaml_lists_every_parameter_with_its_default():
    listed = yaml.safe_load((PACKAGE_DIR / 'config' / 'wbk.yaml').read_text())
    values = listed['wbk']['ros__parameters']
    assert list(values) == [spec.name for spec in SPECS]
    for spec in SPECS:
        default = list(spec.default) if isinstance(spec.default, tuple) else spec.default
        assert values[spec.name] == default, spec.name
