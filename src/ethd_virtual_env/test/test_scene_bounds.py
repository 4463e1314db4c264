"""Scene files are read without blocking and bounded; a new scene's penetration ramps in."""

from __future__ import annotations

import math
import os
import threading

import pytest

from ethd_device.errors import ConfigError
from ethd_virtual_env.scene import (
    MAX_SCENE_BYTES,
    MAX_SCENE_OBJECTS,
    Contact,
    load_scene,
    ramp_contact,
    scene_from_dict,
)


def _load_in_thread(path, timeout=5.0):
    """load_scene(path) in a thread: a load that blocks fails the test instead of hanging it."""
    box = {}

    def run():
        try:
            box['scene'] = load_scene(path)
        except ConfigError as exc:
            box['error'] = str(exc)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(timeout)
    assert not t.is_alive(), f'load_scene({path}) blocked'
    return box


def test_a_fifo_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / 'scene.yaml'
    os.mkfifo(fifo)
    got = _load_in_thread(fifo)
    assert 'not a regular file' in got['error']


def test_a_directory_is_refused(tmp_path):
    assert 'not a regular file' in _load_in_thread(tmp_path)['error']


def test_a_huge_file_is_refused(tmp_path):
    big = tmp_path / 'big.yaml'
    big.write_text('objects: []\n' + '#' * (MAX_SCENE_BYTES + 10) + '\n')
    assert f'at most {MAX_SCENE_BYTES}' in _load_in_thread(big)['error']


def test_too_many_objects_refused():
    objs = [{'id': f'd{i}', 'type': 'disc', 'center': [0.0, 0.4], 'radius': 0.01}
            for i in range(MAX_SCENE_OBJECTS + 1)]
    with pytest.raises(ConfigError, match=f'at most {MAX_SCENE_OBJECTS}'):
        scene_from_dict({'objects': objs})
    assert len(scene_from_dict({'objects': objs[:-1]}).objects) == MAX_SCENE_OBJECTS


def test_not_utf8_refused(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_bytes(b'objects: [\xff\xfe]')
    assert 'UTF-8' in _load_in_thread(bad)['error']


def test_a_good_file_still_loads(tmp_path):
    good = tmp_path / 'ok.yaml'
    good.write_text('objects:\n  - {id: w, type: half_plane, point: [0.02, 0], normal: [-1, 0]}\n')
    assert [o.id for o in _load_in_thread(good)['scene'].objects] == ['w']


def test_ramp_scales_penetration_only():
    inside = Contact(-0.004, 0.0035, 1.0, 0.0, 0.02, 0.4, 'w')  # radius 7.5 mm, 4 mm deep
    assert ramp_contact(inside, 0.0075, 0.0).d == 0.0
    half = ramp_contact(inside, 0.0075, 0.5)
    assert half.d == pytest.approx(-0.002) and half.d_center == pytest.approx(0.0055)
    assert (half.nx, half.cx, half.object_id) == (1.0, 0.02, 'w')
    assert ramp_contact(inside, 0.0075, 1.0) == inside
    free = Contact(0.01, 0.0175, 1.0, 0.0, 0.03, 0.4, 'w')
    assert ramp_contact(free, 0.0075, 0.0) == free
    empty = Contact(math.nan, math.nan, 0.0, 0.0, math.nan, math.nan, '')
    assert ramp_contact(empty, 0.0075, 0.0) is empty


def test_an_alias_chain_is_refused_by_its_expanded_size(tmp_path):
    # 600 bytes that expand to hundreds of thousands of values: an id of anchors of anchors
    lines = ['a0: &a0 [x, x, x, x, x, x, x, x]']
    lines += [f'a{i}: &a{i} [*a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}]'
              for i in range(1, 7)]
    lines += ['objects:', '  - {id: *a6, type: half_plane, point: [0.015, 0.4], '
              'normal: [-1, 0]}']
    path = tmp_path / 'bomb.yaml'
    path.write_text('\n'.join(lines) + '\n')
    assert path.stat().st_size < 1000
    with pytest.raises(ConfigError, match='more than 10000 values'):
        load_scene(path)


@pytest.mark.parametrize('oid, ok', [('wall', True), (7, True), ('w' * 64, True),
                                     ('w' * 65, False), ('', False), ([1, 2], False),
                                     (True, False)])
def test_object_ids_are_short_names(oid, ok):
    data = {'objects': [{'id': oid, 'type': 'disc', 'center': [0.0, 0.4], 'radius': 0.01}]}
    if ok:
        assert scene_from_dict(data).objects[0].id == str(oid)
    else:
        with pytest.raises(ConfigError, match=r'objects\[0\]\.id'):
            scene_from_dict(data)
