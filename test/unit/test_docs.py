"""The documents match the code: docs/ROS_API.md's parameter tables are the config classes' own
``parameter_table()``, every executable, topic, launch file and launch arg is documented, every section a file
cites exists, every relative link resolves, and no file refers outside the repository.

The generated tables sit between ``<!-- generated: MODULE.CLASS [config/FILE.yaml] -->`` and
``<!-- end generated -->`` in docs/ROS_API.md; after a change of a config class or of its YAML file, rewrite them
with ``python3 test/unit/test_docs.py --write`` (from the repository root, inside ``source script/env.sh``).
"""
from __future__ import annotations

import ast
import importlib
import os
import re
import sys
import textwrap
import xml.etree.ElementTree as ET

import pytest
import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
ROS_API = os.path.join(ROOT, 'docs', 'ROS_API.md')
GENERATED = re.compile(r'<!-- generated: (?P<target>\S+)(?: (?P<yaml>\S+))? -->\n(?P<body>.*?)<!-- end generated -->',
                       re.S)
# Every Config class of the package whose parameters a node reads: each must have its generated table.
CONFIG_CLASSES = ('quad_control.sim.settings.SimulatorConfig', 'quad_control.sim.wind.WindConfig',
                  'quad_control.planning.config.PlannerConfig', 'quad_control.control.config.ControllerConfig',
                  'quad_control.mapping.octomap_builder.OctomapBuildConfig',
                  'quad_control.mapping.projection.ProjectionConfig',
                  'quad_control.planning3d.config.Planner3DConfig')
TEXT_DIRS = ('bench', 'config', 'docs', 'launch', 'msg', 'quad_control', 'script', 'test', 'worlds')


def read(path: str) -> str:
    with open(os.path.join(ROOT, path), encoding='utf-8') as stream:
        return stream.read()


def config_class(target: str) -> type:
    module, name = target.rsplit('.', 1)
    return getattr(importlib.import_module(module), name)


def yaml_values(cls: type, path: str) -> str:
    """The values ``path`` (a config/*.yaml file) sets for ``cls``, in the class's field order, as one sentence
    per namespace (the top level, then each of the class's sections)."""
    from quad_control.config import fields_of

    data = yaml.safe_load(read(path)) or {}
    namespace = cls.PREFIX.strip('/')
    if namespace:
        data = data[namespace]
    order = [name for name, _, _ in fields_of(cls)] + list(cls.ALIASES)

    def listed(values: dict) -> str:
        return ', '.join(f'{name} = {values[name]!r}' for name in sorted(
            (n for n in values if n not in cls.SECTIONS), key=lambda n: order.index(n) if n in order else len(order)))

    where = f' (under `{namespace}/`)' if namespace else ''
    lines = [f'`{path}` sets{where}: {listed(data)}.']
    lines += [f'\n`{path}`, `{name}/`: {listed(data[name])}.' for name in cls.SECTIONS if name in data]
    return '\n'.join(textwrap.fill(line, 115, break_long_words=False, break_on_hyphens=False) for line in lines)


def block(target: str, yaml_path: str | None) -> str:
    """What docs/ROS_API.md must hold between the markers of ``target``."""
    text = config_class(target).parameter_table()
    if yaml_path:
        text += '\n\n' + yaml_values(config_class(target), yaml_path)
    return text + '\n'


def rewrite() -> None:
    """Regenerate every generated block of docs/ROS_API.md in place."""
    text = read(ROS_API)
    def regenerate(match: re.Match[str]) -> str:
        start, end = match.span('body')
        return match.group(0)[:start - match.start()] + block(match.group('target'), match.group('yaml')) \
            + match.group(0)[end - match.start():]

    new = GENERATED.sub(regenerate, text)
    with open(ROS_API, 'w', encoding='utf-8') as stream:
        stream.write(new)


def section(text: str, heading: str) -> str:
    """The text of the section ``heading`` (e.g. '## Topics') up to the next heading of the same or a higher
    level."""
    level = heading.split()[0]
    start = text.index(f'\n{heading}\n')
    ends = [m.start() for m in re.finditer(r'\n(#+) ', text[start + 1:]) if len(m.group(1)) <= len(level)]
    return text[start:start + 1 + ends[0]] if ends else text[start:]


def headings(path: str) -> list[str]:
    return [line.lstrip('#').strip() for line in read(path).splitlines() if line.startswith('#')]


def text_files() -> list[str]:
    """The repository's text files (relative paths), without caches and build products."""
    found = [name for name in os.listdir(ROOT) if os.path.isfile(os.path.join(ROOT, name))]
    for top in TEXT_DIRS:
        for folder, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if not d.startswith('.') and d != '__pycache__']
            found += [os.path.relpath(os.path.join(folder, f), ROOT) for f in files]
    texts = []
    for path in found:
        if path.startswith('.') or path.endswith(('.pyc', '.png', '.pgm', '.bt', '.bag')):
            continue
        with open(os.path.join(ROOT, path), 'rb') as stream:
            data = stream.read(4_000_000)
        if b'\0' not in data:
            texts.append(path)
    return texts


@pytest.fixture(scope='module')
def api() -> str:
    return read(ROS_API)


def test_generated_tables_are_the_config_classes_own(api):
    blocks = list(GENERATED.finditer(api))
    assert sorted(m.group('target') for m in blocks) == sorted(CONFIG_CLASSES)
    for match in blocks:
        expected = block(match.group('target'), match.group('yaml'))
        assert match.group('body') == expected, (
            f'docs/ROS_API.md: the table of {match.group("target")} drifted; run python3 test/unit/test_docs.py '
            '--write')


def test_every_executable_is_in_nodes_or_tools(api):
    documented = section(api, '## Nodes') + section(api, '## Tools')
    missing = [name for name in os.listdir(os.path.join(ROOT, 'script')) if f'`{name}' not in documented
               and f'script/{name}' not in documented]
    assert not missing


def test_node_names_are_those_the_executables_give(api):
    table = section(api, '## Nodes')
    names = []
    for name in os.listdir(os.path.join(ROOT, 'script')):
        names += re.findall(r"^    main\('(\w+)'", read(os.path.join('script', name)), re.M)
    assert len(names) >= 12
    rows = [line for line in table.splitlines() if line.startswith('| `')]
    missing = [n for n in names if not any(f'`{n}`' in row.split('|')[2] for row in rows)]
    assert not missing, f'node names missing from docs/ROS_API.md, Nodes: {missing}'


def test_every_executable_has_its_exit_statuses(api):
    table = section(api, '## Exit statuses')
    missing = [name for name in os.listdir(os.path.join(ROOT, 'script'))
               if name != 'env.sh' and f'`{name}`' not in table]
    assert not missing


def test_the_topics_table_is_topics_py(api):
    from quad_control.ros import topics

    names = {value for key, value in vars(topics).items()
             if key.isupper() and isinstance(value, str) and value.startswith('/') and not value.endswith('/')}
    rows = set(re.findall(r'^\| `(/[^`]+)` \|', section(api, '## Topics'), re.M))
    rows -= {'/tf', '/tf_static'}  # tf2's own names, which the nodes take from tf2_ros
    assert len(names) >= 25
    assert names - rows == set(), 'topics of quad_control/ros/topics.py missing from docs/ROS_API.md, Topics'
    assert rows - names == set(), 'docs/ROS_API.md, Topics lists names that quad_control/ros/topics.py lacks'


def test_every_launch_file_and_arg_is_documented(api):
    launch_section = section(api, '## Launch files')
    files = sorted(f for f in os.listdir(os.path.join(ROOT, 'launch')) if f.endswith('.launch'))
    assert len(files) >= 9
    for name in files:
        assert f'\n### {name}\n' in launch_section, f'{name} has no section in docs/ROS_API.md, Launch files'
        text = section(launch_section, f'### {name}')
        args = [a.get('name') for a in ET.parse(os.path.join(ROOT, 'launch', name)).getroot().iter('arg')
                if a.get('value') is None]  # an arg with a value is internal (main.launch's _check_controller)
        missing = [arg for arg in args if f'`{arg}`' not in text]
        assert not missing, f'{name}: args {missing} not in its section of docs/ROS_API.md'


def test_main_launch_arg_defaults_are_the_file_s(api):
    text = section(section(api, '## Launch files'), '### main.launch')
    rows = dict(re.findall(r'^\| `(\w+)` \| ([^|]+) \|', text, re.M))
    args = {a.get('name'): a.get('default') for a in ET.parse(os.path.join(ROOT, 'launch', 'main.launch')).getroot()
            .iter('arg') if a.get('value') is None}
    assert len(args) >= 11
    for name, default in args.items():
        shown = rows[name].strip().strip('`')
        assert (('' if shown == "''" else shown) == default.replace('$(find quad_control)/', '')), \
            f'docs/ROS_API.md shows main.launch arg {name} = {rows[name]}, the file {default!r}'


def node_config_defaults() -> dict[str, object]:
    """{field: default} of the Config classes declared in quad_control/nodes/*.py, from their source."""
    defaults: dict[str, object] = {}
    for name in sorted(os.listdir(os.path.join(ROOT, 'quad_control', 'nodes'))):
        if not name.endswith('.py'):
            continue
        tree = ast.parse(read(os.path.join('quad_control', 'nodes', name)))
        for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
            if not any(isinstance(b, ast.Name) and b.id == 'Config' for b in cls.bases):
                continue
            for item in cls.body:
                if not isinstance(item, ast.AnnAssign) or item.value is None:
                    continue
                if 'ClassVar' in ast.unparse(item.annotation):
                    continue
                value = item.value
                if isinstance(value, ast.Call) and getattr(value.func, 'id', '') == 'param':
                    value = value.args[0]
                defaults[item.target.id] = ast.literal_eval(value)
    return defaults


def test_private_parameters_read_by_the_nodes_are_documented(api):
    read_names = set()
    for name in os.listdir(os.path.join(ROOT, 'quad_control', 'nodes')):
        if name.endswith('.py'):
            source = read(os.path.join('quad_control', 'nodes', name))
            read_names |= set(re.findall(r"get_param\('~(\w+)'", source))
            read_names |= set(re.findall(r"params\.get\('(\w+)'", source))
    from quad_control.evaluation.mission import MissionCriteria

    read_names |= set(MissionCriteria.__dataclass_fields__)
    # The Config classes declared in the node modules, read from their source (those modules import rospy).
    fields = set(node_config_defaults())
    assert {'world', 'octomap', 'rate', 'publish_tf', 'exit_on_done', 'output_dir'} <= fields
    read_names |= fields
    assert len(read_names) >= 20
    missing = sorted(n for n in read_names if f'`~{n}`' not in api)
    assert not missing, f'private parameters not documented as `~name` in docs/ROS_API.md: {missing}'


def documented_value(cell: str) -> object:
    """A default as docs/ROS_API.md's hand-written tables show it: `''`, true/false, a number, `text`."""
    cell = cell.strip().strip('`')
    if cell == "''":
        return ''
    if cell in ('true', 'false'):
        return cell == 'true'
    try:
        return float(cell)
    except ValueError:
        return cell


def test_hand_written_defaults_are_the_code_s(api):
    from quad_control.evaluation.mission import MissionCriteria

    defaults = {name: f.default for name, f in MissionCriteria.__dataclass_fields__.items()}
    defaults.update(node_config_defaults())
    rows = dict(re.findall(r'^\| `~(\w+)` \| ([^|]+) \|', api, re.M))
    checked = 0
    for name, default in defaults.items():
        shown = documented_value(rows[name])
        expected = float(default) if isinstance(default, (int, float)) and not isinstance(default, bool) else default
        assert shown == expected, f'docs/ROS_API.md shows ~{name} = {rows[name]}, the code {default!r}'
        checked += 1
    assert checked >= 15


def cited_sections(pattern: str) -> list[tuple[str, str]]:
    """(file, text after the citation) of each ``pattern, Section`` citation in the repository's text files."""
    cites = []
    for path in text_files():
        if path == os.path.join('test', 'unit', 'test_docs.py'):
            continue
        # Lines joined, without the comment markers a citation may be wrapped across.
        text = re.sub(r'\n\s*(?:#+|//|<!--)?\s*', ' ', read(path)).replace('`', '')
        cites += [(path, m.group(1)) for m in re.finditer(pattern + r', ([^\n]{0,60})', text)]
    return cites


@pytest.mark.parametrize('document, pattern', [('docs/ROS_API.md', r'ROS_API\.md'),
                                               ('bench/README.md', r'bench/README\.md')])
def test_cited_sections_exist(document, pattern):
    names = headings(document)
    cites = cited_sections(pattern)
    assert len(cites) >= (20 if 'ROS_API' in pattern else 3)
    wrong = [(path, after) for path, after in cites if not any(after.startswith(h) for h in names)]
    assert not wrong, f'citations of {document} naming no section of it: {wrong}'


def slug(heading: str) -> str:
    """GitHub's anchor of a heading."""
    return re.sub(r'[^\w\- ]', '', heading.lower()).replace(' ', '-')


def test_relative_links_resolve():
    checked = 0
    for path in ('README.md', 'docs/ROS_API.md', 'docs/CONTRACTS.md', 'bench/README.md'):
        for target in re.findall(r'\]\(([^)\s]+)\)', read(path)):
            if target.startswith(('http://', 'https://')):
                continue
            file, _, anchor = target.partition('#')
            resolved = os.path.normpath(os.path.join(os.path.dirname(path), file)) if file else path
            assert os.path.exists(os.path.join(ROOT, resolved)), f'{path}: link {target} to nothing'
            if anchor:
                assert anchor in {slug(h) for h in headings(resolved)}, f'{path}: anchor {target} not found'
            checked += 1
    assert checked >= 20


def test_nothing_refers_outside_the_repository():
    outside = re.compile('|'.join(['SPEC sect' + 'ion', 'SPEC' + r'\.md', '/work' + '/', r'\bSPEC' + r'\b(?!_)']))
    found = []
    for path in text_files():
        if path == os.path.join('test', 'unit', 'test_docs.py'):
            continue
        for number, line in enumerate(read(path).splitlines(), 1):
            if outside.search(line):
                found.append(f'{path}:{number}: {line.strip()}')
    assert not found


if __name__ == '__main__':
    if sys.argv[1:] != ['--write']:
        sys.exit('usage: python3 test/unit/test_docs.py --write (rewrites the generated tables of docs/ROS_API.md)')
    sys.path.insert(0, ROOT)
    rewrite()
