# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The package's layout: no import cycle, small modules, every folder saying what it holds."""

import ast
import importlib
from pathlib import Path

from support.robots import PACKAGE_DIR

PACKAGE = PACKAGE_DIR / 'wbk_ros'
MAX_LINES = 400


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE_DIR).with_suffix('').parts
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


MODULES = {module_name(path): path for path in PACKAGE.rglob('*.py')}
COMPILED = {module_name(path) for path in PACKAGE.rglob('*.c')}
"""C extensions (built from these sources): modules that import nothing of the package."""


def _under_type_checking(node: ast.AST, parents: dict) -> bool:
    while node in parents:
        node = parents[node]
        if isinstance(node, ast.If) and 'TYPE_CHECKING' in ast.unparse(node.test):
            return True
    return False


def imports_of(name: str) -> set:
    """Modules of the package that `name` imports anywhere (functions too), typing aside."""
    tree = ast.parse(MODULES[name].read_text())
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    found = set()
    for node in ast.walk(tree):
        if _under_type_checking(node, parents):
            continue
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            for alias in node.names:
                child = f'{node.module}.{alias.name}'
                found.add(child if child in MODULES or child in COMPILED else node.module)
    return {module for module in found if module in MODULES and module != name}


def find_cycle(graph: dict):
    """Return one import cycle as a list of modules, or None."""
    visiting, done = [], set()

    def visit(module):
        if module in visiting:
            return visiting[visiting.index(module):] + [module]
        if module in done:
            return None
        visiting.append(module)
        for target in sorted(graph[module]):
            cycle = visit(target)
            if cycle:
                return cycle
        visiting.pop()
        done.add(module)
        return None
    for module in sorted(graph):
        cycle = visit(module)
        if cycle:
            return cycle
    return None


def test_the_package_has_no_import_cycle():
    graph = {name: imports_of(name) for name in MODULES}
    assert find_cycle(graph) is None, ' -> '.join(find_cycle(graph))


def test_every_compiled_helper_is_built():
    for name in sorted(COMPILED):
        assert importlib.import_module(name).__file__.endswith('.so'), name


def test_a_cycle_through_a_local_import_is_found():
    graph = {'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': set()}
    assert find_cycle(graph) == ['a', 'b', 'c', 'a']
    assert find_cycle({'a': {'b'}, 'b': set()}) is None


def test_no_module_is_longer_than_400_lines():
    long = {name: lines for name, path in MODULES.items()
            if (lines := len(path.read_text().splitlines())) > MAX_LINES}
    assert not long


def test_every_folder_says_in_one_line_what_it_holds():
    for folder in [PACKAGE, *(path for path in PACKAGE.rglob('*') if path.is_dir()
                              and path.name != '__pycache__')]:
        init = folder / '__init__.py'
        assert init.is_file(), folder
        docstring = ast.get_docstring(ast.parse(init.read_text()))
        assert docstring and docstring.splitlines()[0].endswith('.'), init
