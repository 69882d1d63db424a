# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A URDF read as ROS reads it: safety checks, declared encodings, vendor tags, joints and mimics.

ROS's URDF parser (tinyxml2) does not process XML namespaces, so a vendor tag such as
`<gazebo:plugin>` whose prefix nobody declared is fine there; this reader parses without
namespace processing too. What it keeps is what the model builder needs beyond Pinocchio: the
URDF type of every joint and every `<mimic>` tag.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import re
from xml.etree.ElementTree import Element, TreeBuilder
from xml.parsers import expat

from wbk_ros.core.errors import ModelError

MAX_DESCRIPTION_BYTES = 10 * 1024 * 1024
"""Largest robot description accepted; real URDFs are well under 1 MiB."""
_DECLARED_ENCODING = re.compile(rb'^\s*<\?xml[^>]*?encoding\s*=\s*["\']([A-Za-z0-9._-]+)["\']')


@dataclass(frozen=True)
class MimicTag:
    """`<mimic joint=leader multiplier offset>` of a follower joint: q_f = m q_l + o."""

    follower: str
    leader: str
    multiplier: float
    offset: float


@dataclass(frozen=True)
class UrdfDescription:
    """A parsed URDF: its element tree, the type of every joint, and its mimic tags."""

    root: Element
    joint_types: dict
    """URDF joint type ("revolute", "continuous", "planar", ...) by joint name."""
    mimics: dict
    """MimicTag by follower joint name, in document order."""

    @property
    def name(self) -> str:
        """Return the robot's name attribute."""
        return self.root.get('name', '')


def read_description_file(path: 'str | os.PathLike') -> str:
    """Return a URDF file's text, decoded as its XML declaration says (UTF-8 by default)."""
    path = Path(path)
    if not path.is_file():
        raise ModelError(f'URDF file not found: {path}')
    if path.stat().st_size > MAX_DESCRIPTION_BYTES:
        raise ModelError(f'URDF file {path} is over the {MAX_DESCRIPTION_BYTES} byte limit')
    raw = path.read_bytes()
    declared = _DECLARED_ENCODING.match(raw)
    encoding = declared.group(1).decode('ascii') if declared else 'utf-8'
    try:
        return raw.decode(encoding)
    except LookupError:
        raise ModelError(f'URDF file {path} declares an unknown encoding "{encoding}"') from None
    except UnicodeDecodeError as error:
        raise ModelError(f'URDF file {path} is not valid {encoding}: byte {error.start} '
                         f'cannot be decoded') from None


def parse_description(xml: str) -> UrdfDescription:
    """Parse a URDF, refusing one that is empty, oversized, entity-laden or without links."""
    if not isinstance(xml, str) or not xml.strip():
        raise ModelError('robot description is empty')
    encoded = xml.encode('utf-8', errors='replace')
    if len(encoded) > MAX_DESCRIPTION_BYTES:
        raise ModelError(f'robot description is {len(encoded)} bytes, '
                         f'over the {MAX_DESCRIPTION_BYTES} byte limit')
    if '<!DOCTYPE' in xml or '<!ENTITY' in xml:
        raise ModelError('robot description declares a DOCTYPE or XML entities; URDF needs none')
    root = _element_tree(encoded)
    if root.tag != 'robot':
        raise ModelError(f'robot description has root element <{root.tag}>, not <robot>')
    if root.find('link') is None:
        raise ModelError(f'robot description "{root.get("name", "")}" has no <link>')
    joint_types = {joint.get('name'): joint.get('type', '') for joint in root.findall('joint')}
    return UrdfDescription(root, joint_types, _mimic_tags(root, joint_types))


def _element_tree(encoded: bytes) -> Element:
    """Parse UTF-8 XML without namespace processing: `a:b` stays a tag name, as in tinyxml2."""
    builder = TreeBuilder()
    parser = expat.ParserCreate('utf-8')
    parser.StartElementHandler = builder.start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(encoded, True)
    except expat.ExpatError as error:
        raise ModelError(f'robot description is not well-formed XML: {error}') from None
    return builder.close()


def _mimic_tags(root: Element, joint_types: dict) -> dict:
    """Read every `<mimic>`; refuse one whose leader the URDF lacks or whose numbers are not."""
    tags = {}
    for joint in root.findall('joint'):
        mimic = joint.find('mimic')
        if mimic is None:
            continue
        follower, leader = joint.get('name'), mimic.get('joint')
        if leader not in joint_types:
            raise ModelError(f'joint "{follower}" mimics joint "{leader}", '
                             'which the URDF does not have')
        try:
            multiplier = float(mimic.get('multiplier', 1.0))
            offset = float(mimic.get('offset', 0.0))
        except ValueError:
            raise ModelError(f'joint "{follower}": <mimic> multiplier and offset must be '
                             'numbers') from None
        tags[follower] = MimicTag(follower, leader, multiplier, offset)
    return tags
