"""
The documentation site's Reference pages, generated from the code (run by ``make docs``).

Nothing here lists a parameter, topic, message, command or scenario key by hand:

- executables: the ``console_scripts`` of every ``src/*/setup.py``;
- node parameters: the ``PARAMS`` specs (:class:`ethd_ros.params.Param`) of every executable's
  module that declares them;
- topics and QoS: every node built (not spun) in a private rclpy context, once per ``timing``,
  and asked for its publishers and subscriptions; the recorded columns from
  :mod:`ethd_bag.schema`;
- messages: the ``.msg`` files of every ``src/*/msg/``;
- the ``ethd`` command: the argparse parser of :func:`ethd_tools.cli.build_parser` (and the
  parsers its pass-through commands hand over to);
- scenario keys: the sections of :mod:`ethd_sim.scenario`, their dataclass defaults and the
  ranges of ``RANGES``; profiles from :mod:`ethd_sim.profiles`.

``python scripts/gen_reference.py [--out DIR]`` writes the pages as Markdown (default
``docs/reference/``, not committed); the MkDocs hook ``scripts/mkdocs_hooks.py`` adds the same
pages to every build without writing them into the tree.
"""

from __future__ import annotations

import argparse
import ast
from dataclasses import MISSING, fields, is_dataclass
import importlib
import inspect
import json
import os
from pathlib import Path
import re
import subprocess
import sys
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'src'
#: infrastructure topics every rclpy node has: not part of the graph's interface
_SKIP_TOPICS = {'/rosout', '/parameter_events'}
#: ``ethd`` sub-commands whose arguments are handed to another parser: (command, choice) ->
#: module:function that builds and parses it
_DELEGATES = {('bag', 'record'): 'ethd_tools.recorder:parse_args',
              ('bag', 'play'): 'ethd_tools.player:parse_args',
              ('view', None): 'ethd_view.app:parse_args'}


# --- small helpers ---
def _md(text: Any) -> str:
    """A value for a Markdown table cell (reST ``code`` as Markdown `code`)."""
    text = re.sub(r':(?:class|func|mod|meth|data|attr|exc):`~?([^`]+)`', r'`\1`', str(text))
    return text.replace('``', '`').replace('|', '\\|').replace('\n', ' ')


def _code(value: Any) -> str:
    """A value as inline code in a table cell (empty strings shown as ``''``)."""
    s = repr(value) if value == '' else str(value)
    return '`' + s.replace('|', '\\|').replace('`', "'") + '`'


def _range(p: Any) -> str:
    if p.choices:
        return ', '.join(p.choices)
    if p.lo is not None and p.hi is not None and not isinstance(p.default, bool):
        return f'[{p.lo:g}, {p.hi:g}]'
    return ''


# --- executables and node parameters ---
def executables() -> list[dict[str, str]]:
    """Every console script of every package: package, name, module, function, summary."""
    out = []
    for setup in sorted(SRC.glob('*/setup.py')):
        tree = ast.parse(setup.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Dict):
                for k, v in zip(node.keys, node.values):
                    if isinstance(k, ast.Constant) and k.value == 'console_scripts':
                        for elt in getattr(v, 'elts', []):
                            name, target = (s.strip() for s in elt.value.split('=', 1))
                            module, func = target.split(':')
                            out.append({'package': setup.parent.name, 'name': name,
                                        'module': module, 'func': func})
    for e in out:
        e['summary'] = _module_summary(e['module'])
    return out


def _module_summary(module: str) -> str:
    """First line of a module's docstring, read without importing it."""
    rel = Path(*module.split('.')).with_suffix('.py')
    for path in SRC.glob(f'*/{rel}'):
        doc = ast.get_docstring(ast.parse(path.read_text())) or ''
        return doc.strip().splitlines()[0] if doc.strip() else ''
    return ''


def node_modules() -> list[dict[str, str]]:
    """The executables whose module declares node parameters (``PARAMS``)."""
    nodes = []
    for e in executables():
        mod = importlib.import_module(e['module'])
        if isinstance(getattr(mod, 'PARAMS', None), list):
            nodes.append(e)
    return nodes


def parameter_table(specs: list[Any]) -> str:
    rows = ['| parameter | default | range / choices | read-only | description |',
            '|---|---|---|---|---|']
    for p in specs:
        rows.append(f'| `{p.name}` | {_code(p.default)} | {_md(_range(p))} | '
                    f"{'yes' if p.read_only else ''} | {_md(p.description)} |")
    return '\n'.join(rows)


# --- topics: the nodes built in a private context ---
def _qos_text(q: Any) -> str:
    rel = q.reliability.name.lower().replace('_', ' ')
    dur = q.durability.name.lower().replace('_', ' ')
    hist = q.history.name.lower().replace('_', '-')
    if hist == 'keep-last':
        hist = f'keep-last {q.depth}'
    return f'{rel}, {dur}, {hist}'


def _introspect() -> list[dict[str, Any]]:
    """(Run in a child process.) Every node built once per timing: name, endpoints, QoS."""
    import rclpy
    from rclpy.node import Node
    found = []
    for timing in ('realtime', 'lockstep'):
        for e in node_modules():
            mod = importlib.import_module(e['module'])
            classes = [c for c in vars(mod).values() if isinstance(c, type)
                       and issubclass(c, Node) and c.__module__ == mod.__name__]
            for cls in classes:
                rclpy.init(args=['--ros-args', '-p', f'timing:={timing}'])
                try:
                    node = cls()
                    ends = []
                    for kind, items in (('pub', node.publishers), ('sub', node.subscriptions)):
                        for ep in items:
                            topic = node.resolve_topic_name(ep.topic_name)
                            msg = ep.msg_type
                            typ = f'{msg.__module__.split(".")[0]}/{msg.__name__}'
                            ends.append({'kind': kind, 'topic': topic, 'type': typ,
                                         'qos': _qos_text(ep.qos_profile)})
                    found.append({'node': node.get_fully_qualified_name(), 'timing': timing,
                                  'package': e['package'], 'exe': e['name'], 'ends': ends})
                    node.destroy_node()
                finally:
                    rclpy.shutdown()
    return found


def introspect() -> list[dict[str, Any]]:
    """
    The nodes' endpoints, from a child process (its DDS participants end with it).

    Discovery is off there, so that the nodes built (a sim publishing ``/joint_states``, ...)
    are never seen by a graph running on the same machine and ROS domain: a controller counts
    its inputs' publishers and would refuse to control.
    """
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='OFF', ROS_STATIC_PEERS='',
               RCUTILS_LOGGING_SEVERITY='ERROR')
    r = subprocess.run([sys.executable, __file__, '--introspect'], capture_output=True,
                       text=True, timeout=120, env=env)
    if r.returncode != 0:
        raise RuntimeError('gen_reference: building the nodes failed:\n' + r.stderr[-3000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


def topics_page(found: list[dict[str, Any]]) -> str:
    topics: dict[str, dict[str, Any]] = {}
    for n in found:
        for ep in n['ends']:
            if ep['topic'] in _SKIP_TOPICS:
                continue
            t = topics.setdefault(ep['topic'], {'type': ep['type'], 'pub': {}, 'sub': {}})
            t[ep['kind']].setdefault(n['node'], {})[n['timing']] = ep['qos']

    def ends(d: dict[str, dict[str, str]]) -> str:
        parts = []
        for node, by in sorted(d.items()):
            if set(by) == {'realtime', 'lockstep'} and by['realtime'] == by['lockstep']:
                parts.append(f"`{node}` ({by['realtime']})")
            elif len(by) == 1:
                (timing, qos), = by.items()
                parts.append(f'`{node}` ({timing} only: {qos})')
            else:
                parts.append(f'`{node}` (' + '; '.join(f'{k}: {v}' for k, v in by.items()) + ')')
        return '<br>'.join(parts)

    lines = ['# Topics and QoS', '',
             'Generated from the nodes themselves: each node executable is built (not spun) '
             'once with `timing:=realtime` and once with `timing:=lockstep`, default '
             'parameters, in the root namespace, and asked for its publishers and '
             'subscriptions (rclpy infrastructure topics `/rosout` and `/parameter_events` '
             'left out). Topic names in the code are relative: with `--ros-args -r __ns:=/NS` '
             '(or `ethd up --namespace NS`) they move to `/NS/...`; `/clock` stays global.', '',
             '| topic | type | published by (QoS) | subscribed by (QoS) |', '|---|---|---|---|']
    for name, t in sorted(topics.items()):
        lines.append(f"| `{name}` | `{t['type']}` | {ends(t['pub'])} | {ends(t['sub'])} |")
    from ethd_bag import schema
    lines += ['', '## Recorded columns', '',
              'What `ethd analyze`, `ethd view` and the headless runner read from each topic '
              '(`ethd_bag/schema.py`): column name and the message field it comes from.', '',
              '| topic | type | header frame | columns (field) | labels |',
              '|---|---|---|---|---|']
    for t in schema.TOPICS:
        cols = ', '.join(f'`{c}` ({p})' for c, p in t.columns.items())
        labs = ', '.join(f'`{c}` ({schema.label_path(p)})' for c, p in t.labels.items())
        lines.append(f'| `{t.name}` | `{t.msgtype}` | {t.frame or ""} | {cols} | {labs} |')
    return '\n'.join(lines) + '\n'


def nodes_page(found: list[dict[str, Any]]) -> str:
    names = {}
    for n in found:
        names[n['exe'], n['package']] = n['node']
    lines = ['# Nodes and parameters', '',
             'Generated from the declared parameter specs (`PARAMS` of each node module, '
             '`ethd_ros.params.Param`): name, default, range or choices, read-only '
             '(structural: fixed at start-up) and the description with its unit. '
             '`ethd param describe NODE` (or `ros2 param describe`) shows the same at run '
             'time. A wrong type, NaN/inf, a value out of range, an unknown choice or a '
             'combination the core refuses is rejected with the reason and changes nothing; '
             'a bad value at start-up stops the node with a one-line error (exit 2).', '']
    for e in node_modules():
        mod = importlib.import_module(e['module'])
        node = names.get((e['name'], e['package']), '?')
        summary = (inspect.getdoc(mod) or '').strip().split('\n\n')[0].replace('\n', ' ')
        lines += [f'## `{node}`', '',
                  f"Executable `{e['package']} {e['name']}` (`ros2 run {e['package']} "
                  f"{e['name']}`, or `ethd run {e['package']} {e['name']}`); module "
                  f"`{e['module']}`.", '', _md(summary), '', parameter_table(mod.PARAMS), '']
    return '\n'.join(lines)


def executables_page() -> str:
    lines = ['# Executables', '',
             'Every `console_scripts` entry of every package (`src/*/setup.py`), run with '
             '`ros2 run PACKAGE NAME` on a ROS install or `ethd run PACKAGE NAME` on the '
             'pip-only one.', '', '| package | executable | module | what it is |',
             '|---|---|---|---|']
    for e in executables():
        lines.append(f"| `{e['package']}` | `{e['name']}` | `{e['module']}:{e['func']}` | "
                     f"{_md(e['summary'])} |")
    return '\n'.join(lines) + '\n'


# --- messages ---
def _msg_line(raw: str) -> tuple[str, str, str, str] | None:
    """(type, name, '= value' or 'default value', comment) of a .msg line; None if none."""
    body, _, comment = raw.partition('#')
    body = body.strip()
    if not body:
        return None
    typ, _, rest = body.partition(' ')
    rest = rest.strip()
    if '=' in rest.split(' ', 1)[0] or rest.split(' ', 1)[-1].lstrip().startswith('='):
        name, _, value = rest.partition('=')
        return typ, name.strip(), f'= {value.strip()}', comment.strip()
    name, _, default = rest.partition(' ')
    return typ, name.strip(), f'default {default.strip()}' if default.strip() else '', \
        comment.strip()


def message_files() -> list[Path]:
    return sorted(SRC.glob('*/msg/*.msg'))


def messages_page() -> str:
    lines = ['# Messages', '',
             'Generated from the `.msg` files (`src/*/msg/*.msg`): every field with its type '
             'and the comment that gives its unit and NaN meaning; constants with their value.',
             '']
    for path in message_files():
        pkg = path.parent.parent.name
        text = path.read_text()
        head: list[str] = []
        rows: list[list[str]] = []
        for raw in text.splitlines():
            if not raw.strip():
                continue
            if raw.lstrip().startswith('#'):
                note = raw.strip().lstrip('#').strip()
                if rows and raw[:1].isspace():  # an indented comment goes on with the field's
                    rows[-1][3] = f'{rows[-1][3]} {note}'.strip()
                elif not rows:
                    head.append(note)
                continue
            parsed = _msg_line(raw)
            if parsed is not None:
                rows.append(list(parsed))
        rows_md = [f'| `{t}` | `{n}` | {_md(v)} | {_md(c)} |' for t, n, v, c in rows]
        lines += [f'## `{pkg}/msg/{path.stem}`', '', ' '.join(head), '',
                  '| type | field / constant | value | meaning |', '|---|---|---|---|', *rows_md,
                  '']
    return '\n'.join(lines)


# --- the ethd command ---
class _Captured(Exception):
    pass


def _capture_parser(target: str) -> argparse.ArgumentParser:
    """The parser a function builds, caught when it is about to parse."""
    module, func = target.split(':')
    fn = getattr(importlib.import_module(module), func)
    saved = argparse.ArgumentParser.parse_args, argparse.ArgumentParser.parse_known_args

    def grab(self, *_a, **_k):
        raise _Captured(self)
    argparse.ArgumentParser.parse_args = grab
    argparse.ArgumentParser.parse_known_args = grab
    try:
        fn([])
    except _Captured as c:
        return c.args[0]
    finally:
        argparse.ArgumentParser.parse_args, argparse.ArgumentParser.parse_known_args = saved
    raise RuntimeError(f'{target} built no parser')


def _options_table(p: argparse.ArgumentParser) -> list[str]:
    rows = ['| argument | default | choices | help |', '|---|---|---|---|']
    for a in p._actions:
        if isinstance(a, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        name = ', '.join(a.option_strings) or a.dest
        if a.metavar and a.option_strings:
            name += f' {a.metavar}'
        default = '' if a.default in (None, False, [], argparse.SUPPRESS) else _code(a.default)
        if a.required and a.option_strings:
            default = '(required)'
        choices = ', '.join(str(c) for c in a.choices) if a.choices else ''
        rows.append(f'| `{_md(name)}` | {default} | {_md(choices)} | {_md(a.help or "")} |')
    return rows


def _usage(p: argparse.ArgumentParser) -> str:
    return ' '.join(p.format_usage().split()).removeprefix('usage: ')


def cli_commands() -> list[str]:
    from ethd_tools.cli import build_parser
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return list(sub.choices)


def cli_page() -> str:
    os.environ['COLUMNS'] = '100'
    from ethd_tools.cli import build_parser
    root = build_parser()
    sub = next(a for a in root._actions if isinstance(a, argparse._SubParsersAction))
    helps = {c.dest: c.help for c in sub._choices_actions}
    lines = ['# The `ethd` command', '',
             'Generated from the argparse parser of `ethd_tools/cli.py` (`build_parser`) and '
             'the parsers its pass-through commands hand their arguments to. On the pip-only '
             'install `ethd` is `python -m ethd_tools.cli` (after `source scripts/env.sh`), '
             'also installed as `install/lib/ethd_tools/ethd`. Errors print one line and exit '
             '2; a graph run that failed (no valid tick, its topics mixed with another '
             "source's) exits 1; SIGINT, SIGTERM and SIGHUP stop a command with 130, 143 and 129.",
             '',
             '| command | what it does |', '|---|---|']
    lines += [f'| [`ethd {n}`](#ethd-{n}) | {_md(helps.get(n, ""))} |' for n in sub.choices]
    lines.append('')
    for name, p in sub.choices.items():
        lines += [f'## `ethd {name}` {{#ethd-{name}}}', '', _md(helps.get(name, '')), '']
        delegated = [(k, v) for k, v in _DELEGATES.items() if k[0] == name]
        whole = [v for k, v in delegated if k[1] is None]  # the arguments are another parser's
        if not whole:
            lines += ['```text', _usage(p), '```', '', *_options_table(p), '']
        for (cmd, choice), target in delegated:
            dp = _capture_parser(target)
            title = f'ethd {cmd} {choice}' if choice else f'ethd {cmd}'
            usage = _usage(dp)
            usage = usage[len(dp.prog):].strip() if usage.startswith(dp.prog) else usage
            if choice:
                lines += [f'### `{title}` {{#ethd-{cmd}-{choice}}}', '']
            lines += ['```text', f'{title} {usage}', '```', '', *_options_table(dp), '']
    return '\n'.join(lines)


# --- scenario keys and profiles ---
def _field_comments(cls: type) -> dict[str, str]:
    """Name -> the trailing comment of its line in the class body."""
    out = {}
    try:
        src = inspect.getsource(cls)
    except (OSError, TypeError):
        return out
    for line in src.splitlines():
        m = re.match(r'^\s+([a-z_][a-z0-9_]*)\s*:[^#]*#\s*(.*)$', line)
        if m:
            out.setdefault(m.group(1), m.group(2).strip())
    return out


def _default_of(f: Any) -> Any:
    if f.default is not MISSING:
        return f.default
    if f.default_factory is not MISSING:
        return f.default_factory()
    return MISSING


def scenario_keys() -> list[dict[str, Any]]:
    """Every settable scenario key: dotted key, default, range, description."""
    from ethd_sim import scenario as sc
    keys: dict[str, dict[str, Any]] = {}

    def add(key: str, default: Any = '', doc: str = '') -> None:
        rng = sc.RANGES.get(key)
        keys.setdefault(key, {'key': key, 'default': default, 'doc': doc,
                              'range': f'[{rng[0]:g}, {rng[1]:g}]' if rng else ''})

    top = {f.name: f for f in fields(sc.Scenario)}
    top_notes = _field_comments(sc.Scenario)

    def add_top(key: str, field_name: str) -> None:
        f = top.get(field_name)
        d = _default_of(f) if f is not None else MISSING
        add(key, '' if d is MISSING else d, top_notes.get(field_name, ''))

    for name in sorted(sc._TOP):
        if name in sc._SECTIONS or name == 'sensors':
            continue
        add_top(name, name)
    for key in sc.SENSOR_KEYS:
        add_top(f'sensors.{key}', f'sensor_{key}')
    # a section's keys that are also its node's parameters (ethd_<section>): the parameter's
    # description (with its unit) says more than the dataclass comment
    node_docs: dict[str, dict[str, str]] = {}
    for e in node_modules():
        if e['package'].startswith('ethd_'):
            specs = importlib.import_module(e['module']).PARAMS
            node_docs[e['package'][5:]] = {q.name: q.description for q in specs}
    for section, cls in sc._SECTIONS.items():
        notes = dict(_field_comments(cls))
        for name, desc in node_docs.get(section, {}).items():
            if name in {f.name for f in fields(cls)}:
                notes[name] = desc
        if section == 'controller' and 'control_mode' in node_docs.get(section, {}):
            notes['mode'] = node_docs[section]['control_mode']
        for f in fields(cls):
            if not f.init:
                continue
            d = _default_of(f)
            if is_dataclass(d):
                sub = _field_comments(type(d))
                for g in fields(d):
                    k = f'{section}.{f.name}.{g.name}'
                    if k in sc.RANGES:
                        add(k, getattr(d, g.name), sub.get(g.name, ''))
                continue
            add(f'{section}.{f.name}', '' if d is MISSING else d, notes.get(f.name, ''))
    for key in sc.RANGES:
        add(key)
    for k in keys.values():
        # a number (or list of numbers) without a range cannot be set from a scenario
        d = k['default']
        numeric = (isinstance(d, (int, float)) and not isinstance(d, bool)) or (
            isinstance(d, tuple) and all(isinstance(v, (int, float)) for v in d))
        k['settable'] = not (numeric and '.' in k['key'] and k['key'] not in sc.RANGES)
    return list(keys.values())


def scenarios_page() -> str:
    import yaml

    from ethd_device.paths import package_data
    lines = ['# Scenario keys', '',
             'Generated from `ethd_sim/scenario.py`: the top-level keys, the sections '
             '(`controller`, `estimator`, `finger`, `physics`: their dataclass fields and '
             'defaults), `sensors`, and the checked range of every numeric key (`RANGES`; '
             'each element of a list value). Set any of them in a scenario file or with '
             '`--set KEY=VALUE` (dotted key, YAML value: '
             "`--set finger.radius=0.009`, `--set controller.passivity_control=true`). "
             'An unknown key, a wrong type or a value out of range is an error naming the '
             "dotted key and the range. A default shown empty is the scenario's to give (or "
             "the profile's).", '',
             '| key | default | range | note |', '|---|---|---|---|']
    fixed = []
    for k in scenario_keys():
        d = k['default']
        dtext = _code(list(d) if isinstance(d, tuple) else d) if d != '' else ''
        row = f"| `{k['key']}` | {dtext} | {k['range']} | {_md(k['doc'])} |"
        (lines if k['settable'] else fixed).append(row)
    if fixed:
        lines += ['', '## Fixed in a scenario', '',
                  'Fields of the sections that a scenario cannot set (a numeric field without a '
                  'range in `RANGES`: setting one is an error, `cannot be set from a scenario`). '
                  'Where the node has a parameter of that name, set it there '
                  '([nodes](nodes.md)).', '', '| field | default | range | note |',
                  '|---|---|---|---|', *fixed]
    lines += ['', '## Bundled scenarios', '',
              'The YAML files of `src/ethd_sim/config/` (the name to give `ethd experiment`, '
              "`ethd up`, or the sim's `scenario` parameter).", '',
              '| scenario | duration (s) | law | profile | description |', '|---|---|---|---|---|']
    cfg = Path(package_data('ethd_sim', 'config')) if _has_pkg_data() else SRC / 'ethd_sim/config'
    for f in sorted(cfg.glob('*.yaml')):
        data = yaml.safe_load(f.read_text()) or {}
        law = (data.get('controller') or {}).get('mode', '')
        lines.append(f"| `{f.stem}` | {data.get('duration', '')} | {law} | "
                     f"{data.get('profile', 'default')} | {_md(data.get('description', ''))} |")
    sweeps = sorted((SRC / 'ethd_sim/config/sweeps').glob('*.yaml'))
    if sweeps:
        lines += ['', '## Named sweeps', '', '`ethd sweep --named NAME` (`src/ethd_sim/config/'
                  'sweeps/`; `zwidth` and `radius_estimate` are built in).', '',
                  '| name | file |', '|---|---|']
        lines += [f'| `{s.stem}` | `src/ethd_sim/config/sweeps/{s.name}` |' for s in sweeps]
    return '\n'.join(lines) + '\n'


def _has_pkg_data() -> bool:
    return False  # read the source tree: the docs describe what is in the repository


def profiles_page() -> str:
    from ethd_sim.profiles import PAPER_WHY, PROFILES
    names = list(PROFILES)
    keys = sorted({k for p in PROFILES.values() for k in p})
    lines = ['# Profiles', '',
             'Generated from `ethd_sim/profiles.py`: a profile is a named bundle of scenario '
             "keys, chosen with a scenario's `profile` key, `--profile NAME` or `--set "
             'profile=NAME`. Precedence: profile < scenario file < `--set`. A key a profile '
             'leaves out keeps its default (the "Scenario keys" page).', '',
             '| key | ' + ' | '.join(f'`{n}`' for n in names) + ' | why (paper profile) |',
             '|---|' + '---|' * len(names) + '---|']
    from ethd_sim import scenario as sc
    defaults = {k['key']: k['default'] for k in scenario_keys()}
    del sc
    for k in keys:
        cells = []
        for n in names:
            v = PROFILES[n].get(k, defaults.get(k, ''))
            cells.append(_code(v) + ('' if k in PROFILES[n] else ' (default)'))
        lines.append(f'| `{k}` | ' + ' | '.join(cells) + f' | {_md(PAPER_WHY.get(k, ""))} |')
    return '\n'.join(lines) + '\n'


def registries_page() -> str:
    from ethd_controller.control_law import get_law, law_names
    from ethd_ring_driver.backend import BACKENDS, backend_class
    from ethd_virtual_env.scene import get_shape, shape_types
    lines = ['# Registries', '',
             'Generated from the registries themselves: what is registered when the docs are '
             'built. A new law, shape or backend appears here (and as a choice of its '
             'parameter or scene key) without any other change; see '
             '[Contributing](../contributing.md).', '',
             '## Control laws (`ethd_controller.control_law`)', '',
             'The `control_mode` parameter / `controller.mode` scenario key.', '',
             '| name | class | description |', '|---|---|---|']
    for n in law_names():
        c = get_law(n)
        lines.append(f'| `{n}` | `{c.__module__}.{c.__name__}` | {_md(c.description)} |')
    lines += ['', '## Scene shapes (`ethd_virtual_env.scene`)', '',
              'The `type` of a scene-file object; its keys are the dataclass fields after `id`.',
              '', '| type | class | fields | what it is | its entry |', '|---|---|---|---|---|']
    for t in shape_types():
        c = get_shape(t)
        flds = ', '.join(f'`{f.name}`' for f in fields(c) if f.name != 'id')
        doc = (inspect.getdoc(c) or '').split('\n')[0]
        entry = (inspect.getdoc(c.from_dict) or '').split('\n')[0]
        lines.append(f'| `{t}` | `{c.__module__}.{c.__name__}` | {flds} | {_md(doc)} | '
                     f'{_md(entry)} |')
    lines += ['', '## Ring backends (`ethd_ring_driver.backend`)', '',
              "The ring driver's `backend` parameter; each adds its own parameters "
              '([nodes](nodes.md)).', '', '| name | class | what it is |', '|---|---|---|']
    for n, target in BACKENDS.items():
        c = backend_class(n)
        doc = (inspect.getdoc(c) or '').split('\n')[0]
        lines.append(f'| `{n}` | `{target}` | {_md(doc)} |')
    from ethd_drive import backend as drive_backend
    lines += ['', '## Drive backends (`ethd_drive.backend`)', '',
              "The drive node's `backend` parameter ([a real device](../real-device.md)); each "
              'adds its own parameters ([nodes](nodes.md)).', '', '| name | class | what it is |',
              '|---|---|---|']
    for n, target in drive_backend.BACKENDS.items():
        c = drive_backend.backend_class(n)
        doc = (inspect.getdoc(c) or '').split('\n')[0]
        lines.append(f'| `{n}` | `{target}` | {_md(doc)} |')
    return '\n'.join(lines) + '\n'


# --- the pages ---
def index_page() -> str:
    return '\n'.join([
        '# Reference', '',
        'Every page here is generated from the code at build time (`scripts/gen_reference.py`, '
        'run by `make docs`): a parameter, topic, message, command or scenario key added to the '
        'code appears here on the next build, and one removed disappears.', '',
        '- [Executables](executables.md): every `console_scripts` entry of `src/*/setup.py`.',
        '- [Nodes and parameters](nodes.md): the declared `Param` specs of every node.',
        '- [Topics and QoS](topics.md): publishers, subscriptions and QoS of the nodes as '
        'built, and the recorded columns.',
        '- [Messages](messages.md): the `.msg` files.',
        '- [The `ethd` command](cli.md): every command and option, from argparse.',
        '- [Scenario keys](scenario.md): every key, default and range (`RANGES`), the bundled '
        'scenarios and sweeps.',
        '- [Profiles](profiles.md): the keys of each profile.',
        '- [Registries](registries.md): the control laws, scene shapes, ring and drive '
        'backends registered.', ''])


def pages() -> dict[str, str]:
    """Reference page path (under docs/) -> Markdown."""
    found = introspect()
    return {'reference/index.md': index_page(),
            'reference/executables.md': executables_page(),
            'reference/nodes.md': nodes_page(found),
            'reference/topics.md': topics_page(found),
            'reference/messages.md': messages_page(),
            'reference/cli.md': cli_page(),
            'reference/scenario.md': scenarios_page(),
            'reference/profiles.md': profiles_page(),
            'reference/registries.md': registries_page()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--out', default=str(ROOT / 'docs'),
                    help='write the pages under OUT/reference/ (default: docs/)')
    ap.add_argument('--introspect', action='store_true', help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.introspect:
        print(json.dumps(_introspect()))
        return 0
    for rel, text in pages().items():
        path = Path(args.out) / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
