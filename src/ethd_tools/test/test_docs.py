"""
The documentation stays true: the site builds with no warnings, its reference is the code's.

The site is built (``mkdocs build --strict``, as ``make docs`` does) into a temporary folder, or
taken from ``make docs`` under ``make test`` (:data:`SITE_ENV`); then the README's length and the
absence of lab history are checked, and the generated reference must hold every ``ethd`` command
and option, every executable, every node parameter with its default, every topic, message field and
scenario key: all read here from the code, not from a list. With ``/usr/bin/chromium`` the front
page and a tutorial are opened in headless Chromium and their screenshots must show the page and
its figure.
"""

import argparse
import ast
from dataclasses import MISSING, fields, is_dataclass, replace
from html.parser import HTMLParser
import importlib
import os
from pathlib import Path
import shutil
import subprocess
import sys

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
README = ROOT / 'README.md'
CHROMIUM = Path('/usr/bin/chromium')
#: phrases of a lab notebook, not of user documentation
HISTORY = ('earlier round', 'the round that', 'history:', 'earlier rounds', 'tried and dropped')


class _Page(HTMLParser):
    """Headings, table rows (cell texts) under each h2, and the whole text of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.section = ''
        self.rows: dict[str, list[list[str]]] = {'': []}
        self.text: list[str] = []
        self._in_h2 = False
        self._h2: list[str] = []
        self._cell: list[str] | None = None
        self._row: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag == 'h2':
            self._in_h2, self._h2 = True, []
        elif tag == 'tr':
            self._row = []
        elif tag in ('td', 'th'):
            self._cell = []

    def handle_endtag(self, tag):
        if tag == 'h2':
            self._in_h2 = False
            self.section = ''.join(self._h2).strip().rstrip('¶').strip()
            self.rows.setdefault(self.section, [])
        elif tag in ('td', 'th') and self._cell is not None and self._row is not None:
            self._row.append(''.join(self._cell).strip())
            self._cell = None
        elif tag == 'tr' and self._row is not None:
            self.rows[self.section].append(self._row)
            self._row = None

    def handle_data(self, data):
        self.text.append(data)
        if self._in_h2:
            self._h2.append(data)
        if self._cell is not None:
            self._cell.append(data)


def _page(site: Path, rel: str) -> _Page:
    p = _Page()
    p.feed((site / rel).read_text())
    return p


#: environment variable naming a site ``make docs`` has just built (``mkdocs build --strict``,
#: which stops on any warning): ``make test`` builds the docs first and hands the site over
#: instead of building it a second time; without it (a file run alone) the fixture builds one
SITE_ENV = 'ETHD_TEST_SITE'


@pytest.fixture(scope='module')
def site(tmp_path_factory):
    built = os.environ.get(SITE_ENV)
    if built and (Path(built) / 'index.html').is_file():
        return Path(built)
    out = tmp_path_factory.mktemp('site')
    env = dict(os.environ, NO_MKDOCS_2_WARNING='1')
    r = subprocess.run([sys.executable, '-m', 'mkdocs', 'build', '--strict',
                        '--config-file', str(ROOT / 'mkdocs.yml'), '--site-dir', str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, f'mkdocs build --strict failed:\n{r.stdout}\n{r.stderr}'
    assert 'WARNING' not in r.stderr, r.stderr
    return out


def test_readme_is_short():
    n = len(README.read_text().splitlines())
    assert n <= 250, f'README.md has {n} lines (at most 250: the rest belongs in docs/)'


def test_no_lab_history_in_readme_or_docs(site):
    texts = {README: README.read_text()}
    texts.update({p: p.read_text() for p in (ROOT / 'docs').rglob('*.md')})
    texts.update({p: ' '.join(_page(site, str(p.relative_to(site))).text)
                  for p in (site / 'reference').glob('*.html')})
    for path, text in texts.items():
        low = text.lower()
        for phrase in HISTORY:
            assert phrase not in low, f'{path}: "{phrase}" (lab history: commit messages)'


def test_readme_figure_and_links_exist():
    text = README.read_text()
    for target in ('docs/figures/comparison.png',):
        assert target in text and (ROOT / target).is_file(), target


# --- the reference holds what the code declares ---
def _console_scripts() -> list[tuple[str, str, str]]:
    """(package, executable, module) of every console script, read from src/*/setup.py."""
    out = []
    for setup in sorted((ROOT / 'src').glob('*/setup.py')):
        for node in ast.walk(ast.parse(setup.read_text())):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and '=' in node.value and ':' in node.value:
                name, target = (s.strip() for s in node.value.split('=', 1))
                out.append((setup.parent.name, name, target.split(':')[0]))
    return out


def _node_modules() -> list[tuple[str, object]]:
    mods = []
    for _pkg, _exe, module in _console_scripts():
        mod = importlib.import_module(module)
        if isinstance(getattr(mod, 'PARAMS', None), list):
            mods.append((module, mod))
    return mods


def test_every_executable_in_reference(site):
    rows = _page(site, 'reference/executables.html').rows['']
    have = {(r[0], r[1]) for r in rows if len(r) >= 2}
    scripts = _console_scripts()
    assert {pkg for pkg, _, _ in scripts} >= {'ethd_ring_driver', 'ethd_estimator',
                                                'ethd_virtual_env', 'ethd_controller',
                                                'ethd_sim'}
    for pkg, exe, _ in scripts:
        assert (pkg, exe) in have, (pkg, exe)


def test_every_node_parameter_in_reference_with_its_default(site):
    page = _page(site, 'reference/nodes.html')
    mods = _node_modules()
    assert len(mods) >= 5
    for module, mod in mods:
        # a node named after its package, or the module's NODE (a package of two nodes)
        node = '/' + getattr(mod, 'NODE', module.split('.')[0])
        assert node in page.rows, f'no section for {node} ({module})'
        rows = {r[0]: r for r in page.rows[node] if r}
        for p in mod.PARAMS:
            assert p.name in rows, (node, p.name)
            default = repr(p.default) if p.default == '' else str(p.default)
            assert rows[p.name][1] == default, (node, p.name, rows[p.name][1], default)


def test_a_changed_default_changes_the_reference(monkeypatch):
    sys.path.insert(0, str(ROOT / 'scripts'))
    try:
        import gen_reference
    finally:
        sys.path.remove(str(ROOT / 'scripts'))
    module, mod = _node_modules()[0]
    first = mod.PARAMS[0]
    changed = replace(first, default='a-default-no-code-has', choices=())
    monkeypatch.setattr(mod, 'PARAMS', [changed, *mod.PARAMS[1:]])
    assert f'| `{first.name}` | `a-default-no-code-has` |' in gen_reference.nodes_page([])


def test_every_ethd_command_and_option_in_reference(site):
    from ethd_tools.cli import build_parser
    text = ' '.join(_page(site, 'reference/cli.html').text)
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert len(sub.choices) >= 10
    for name, parser in sub.choices.items():
        assert f'ethd {name}' in text, name
        for action in parser._actions:
            for opt in action.option_strings:
                if opt not in ('-h', '--help'):
                    assert opt in text, (name, opt)


def test_every_topic_and_message_field_in_reference(site):
    from ethd_bag import schema
    topics = ' '.join(_page(site, 'reference/topics.html').text)
    for t in schema.TOPICS:
        assert schema.resolve(t.name) in topics, t.name
    for name, _type in (schema.MARKERS, schema.CLOCK):
        assert schema.resolve(name) in topics, name
    page = _page(site, 'reference/messages.html')
    msgs = sorted((ROOT / 'src').glob('*/msg/*.msg'))
    assert msgs
    for path in msgs:
        section = f'{path.parent.parent.name}/msg/{path.stem}'
        assert section in page.rows, section
        names = {r[1] for r in page.rows[section] if len(r) > 1}
        for line in path.read_text().splitlines():
            line = line.split('#', 1)[0].strip()
            if line:
                field = line.split()[1].split('=')[0]
                assert field in names, (section, field)


def test_every_scenario_key_in_reference(site):
    from ethd_sim import scenario as sc
    rows = {r[0]: r for r in _page(site, 'reference/scenario.html').rows[''] if r}
    keys = set(sc.RANGES)
    for section, cls in sc._SECTIONS.items():
        for f in fields(cls):
            default = (f.default if f.default is not MISSING else
                       f.default_factory() if f.default_factory is not MISSING else None)
            numeric = (isinstance(default, (int, float)) and not isinstance(default, bool)) \
                or isinstance(default, tuple)
            if f.init and not is_dataclass(default) and not numeric:
                keys.add(f'{section}.{f.name}')  # numbers: settable only with a range
    keys |= {f'sensors.{k}' for k in sc.SENSOR_KEYS}
    keys |= {k for k in sc._TOP if k not in sc._SECTIONS and k != 'sensors'}
    for key in sorted(keys):
        assert key in rows, key
        if key in sc.RANGES:
            lo, hi = sc.RANGES[key]
            assert rows[key][2] == f'[{lo:g}, {hi:g}]', (key, rows[key][2])


# --- in a real browser ---
def _screenshot(url: str, png: Path, profile: Path, height: int) -> None:
    r = subprocess.run([str(CHROMIUM), '--headless', '--no-sandbox', '--disable-gpu',
                        '--disable-background-networking', '--disable-component-update',
                        '--disable-sync', '--no-first-run', f'--user-data-dir={profile}',
                        '--hide-scrollbars', f'--window-size=1280,{height}',
                        f'--screenshot={png}', url],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and png.is_file(), r.stderr[-2000:]


def _orange_pixels(png: Path) -> int:
    """Pixels of matplotlib's C1 orange (F_e in the paper-layout figures)."""
    from matplotlib.image import imread
    img = imread(png)[..., :3]
    c1 = np.array([1.0, 0x7f / 255, 0x0e / 255])
    return int((np.abs(img - c1).max(axis=-1) < 0.08).sum())


@pytest.mark.skipif(not CHROMIUM.exists(),
                    reason='no /usr/bin/chromium (scripts/setup.sh installs it with apt-get '
                           'where it can)')
@pytest.mark.parametrize('page', ['index.html', 'tutorials/reproduce-paper.html'])
def test_pages_render_with_their_figure_in_chromium(site, tmp_path, page):
    png = tmp_path / 'shot.png'
    _screenshot((site / page).as_uri(), png, tmp_path / 'profile', 4000)
    assert png.stat().st_size > 20_000, 'a near-empty screenshot'
    from matplotlib.image import imread
    img = imread(png)[..., :3]
    colours = len(np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0))
    assert colours > 200, f'{page}: only {colours} colours: no page rendered'
    assert _orange_pixels(png) > 200, f'{page}: the figure is not on the page'
    shutil.rmtree(tmp_path / 'profile', ignore_errors=True)


def test_a_broken_link_fails_the_build(tmp_path):
    """The site's settings (strict, validation) make a dangling link an error, not a warning."""
    import yaml
    cfg = yaml.safe_load((ROOT / 'mkdocs.yml').read_text())
    docs = tmp_path / 'docs'
    docs.mkdir()
    (docs / 'index.md').write_text('# Home\n\nSee [the parameters](reference/nodes.md#gone).\n')
    cfg.update(docs_dir=str(docs), site_dir=str(tmp_path / 'site'), nav=['index.md'])
    cfg.pop('hooks', None)
    cfg.pop('extra_css', None)
    (tmp_path / 'mkdocs.yml').write_text(yaml.safe_dump(cfg))
    r = subprocess.run([sys.executable, '-m', 'mkdocs', 'build', '--strict',
                        '--config-file', str(tmp_path / 'mkdocs.yml')],
                       capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, NO_MKDOCS_2_WARNING='1'))
    assert r.returncode != 0, 'a link to a missing page built without an error'
    assert 'reference/nodes.md' in r.stderr + r.stdout
