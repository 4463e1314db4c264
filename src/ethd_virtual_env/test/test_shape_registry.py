"""Shapes by name: the built-ins are registered, and a new shape plugs in from this test."""

from dataclasses import dataclass
import math

from builtin_interfaces.msg import Time
import pytest
from visualization_msgs.msg import Marker

from ethd_device.errors import ConfigError
from ethd_virtual_env.markers import scene_markers, state_markers
from ethd_virtual_env.scene import (
    Box,
    Disc,
    HalfPlane,
    MarkerGeometry,
    Scene,
    Shape,
    get_shape,
    read_positive,
    read_vec,
    register_shape,
    scene_from_dict,
    shape_types,
    unregister_shape,
)


@dataclass(frozen=True)
class Capsule(Shape):
    """A solid capsule: the points within ``radius`` of the segment a-b."""

    id: str
    a: tuple[float, float]
    b: tuple[float, float]
    radius: float

    @classmethod
    def from_dict(cls, oid, data, where):
        a, b = read_vec(data, 'a', where), read_vec(data, 'b', where)
        if a == b:
            raise ConfigError(f'{where}: a and b must differ')
        return cls(oid, a, b, read_positive(data, 'radius', where))

    def _closest(self, x, y):
        (ax, ay), (bx, by) = self.a, self.b
        ux, uy = bx - ax, by - ay
        t = min(max(((x - ax) * ux + (y - ay) * uy) / (ux * ux + uy * uy), 0.0), 1.0)
        return ax + t * ux, ay + t * uy

    def sdf(self, x, y):
        cx, cy = self._closest(x, y)
        r = math.hypot(x - cx, y - cy)
        if r < 1e-15:  # on the axis: the side to the left of a->b
            ux, uy = self.b[0] - self.a[0], self.b[1] - self.a[1]
            u = math.hypot(ux, uy)
            return -self.radius, -uy / u, ux / u
        return r - self.radius, (x - cx) / r, (y - cy) / r

    def marker(self, near):
        (ax, ay), (bx, by) = self.a, self.b
        th = math.atan2(by - ay, bx - ax)
        n = 12
        pts = [(bx + self.radius * math.cos(th - math.pi / 2 + math.pi * i / n),
                by + self.radius * math.sin(th - math.pi / 2 + math.pi * i / n))
               for i in range(n + 1)]
        pts += [(ax + self.radius * math.cos(th + math.pi / 2 + math.pi * i / n),
                 ay + self.radius * math.sin(th + math.pi / 2 + math.pi * i / n))
                for i in range(n + 1)]
        return MarkerGeometry('polygon', points=tuple(pts))


@pytest.fixture
def capsule():
    register_shape('capsule')(Capsule)
    yield Capsule
    unregister_shape('capsule')


ENTRY = {'id': 'bar', 'type': 'capsule', 'a': [0.0, 0.0], 'b': [0.02, 0.0], 'radius': 0.005}


def test_builtin_shapes_registered():
    assert shape_types()[:3] == ('half_plane', 'disc', 'box')
    assert (get_shape('half_plane'), get_shape('disc'), get_shape('box')) == (HalfPlane, Disc, Box)


def test_new_shape_parses_and_round_trips(capsule):
    data = {'objects': [ENTRY, {'id': 'wall', 'type': 'half_plane', 'point': [0.015, 0.0],
                                'normal': [-1.0, 0.0]}]}
    scene = scene_from_dict(data)
    assert scene.objects[0] == Capsule('bar', (0.0, 0.0), (0.02, 0.0), 0.005)
    assert scene.to_dict() == data
    assert scene_from_dict(scene.to_dict()).objects == scene.objects


@pytest.mark.parametrize('p,radius,d,n,closest', [
    ((0.01, 0.015), 0.002, 0.008, (0.0, -1.0), (0.01, 0.005)),    # beside the segment
    ((0.03, 0.0), 0.0, 0.005, (-1.0, 0.0), (0.025, 0.0)),         # beyond end b
    ((-0.003, -0.004), 0.0, 0.0, (0.6, 0.8), (-0.003, -0.004)),   # on end a's cap
    ((0.01, 0.002), 0.0, -0.003, (0.0, -1.0), (0.01, 0.005)),     # inside
    ((0.01, 0.0), 0.001, -0.006, (0.0, -1.0), (0.01, 0.005)),     # on the axis
])
def test_new_shape_distances_and_normals(capsule, p, radius, d, n, closest):
    c = scene_from_dict({'objects': [ENTRY]}).contact(*p, radius)
    assert c.d == pytest.approx(d, abs=1e-12)
    assert (c.nx, c.ny) == pytest.approx(n)
    assert (c.cx, c.cy) == pytest.approx(closest)
    assert c.object_id == 'bar'


def test_new_shape_nearest_object_among_builtins(capsule):
    scene = Scene([Capsule('bar', (0.0, 0.0), (0.02, 0.0), 0.005), Disc('d', (0.05, 0.0), 0.01)])
    assert scene.contact(0.03, 0.0, 0.0).object_id == 'bar'   # 5 mm vs 10 mm
    assert scene.contact(0.038, 0.0, 0.0).object_id == 'd'


def test_new_shape_yields_a_marker(capsule):
    scene = scene_from_dict({'objects': [ENTRY]})
    (m,) = scene_markers(scene, Time())
    assert m.ns == 'objects' and m.type == Marker.TRIANGLE_LIST and m.text == 'bar'
    obj = scene.objects[0]
    rim = obj.marker((0.0, 0.42)).points
    assert len(m.points) == 3 * len(rim) == 3 * 26  # a fan of triangles around the mean
    assert all(abs(obj.sdf(x, y)[0]) < 1e-12 for x, y in rim)  # every vertex on the surface
    assert {(p.x, p.y) for p in m.points[1::3]} == set(rim)
    arr = state_markers(scene, Time(), (0.0, 0.42), 0.012, (0.0, 0.42), 0.0075, (0.1, 0.0),
                        (0.0, 0.0))
    assert [m.type for m in arr.markers if m.ns == 'objects'] == [Marker.TRIANGLE_LIST]


def test_new_shape_errors_name_the_entry(capsule):
    with pytest.raises(ConfigError, match=r'objects\[0\].radius'):
        scene_from_dict({'objects': [dict(ENTRY, radius=-1)]})
    with pytest.raises(ConfigError, match='a and b must differ'):
        scene_from_dict({'objects': [dict(ENTRY, b=[0.0, 0.0])]})
    with pytest.raises(ConfigError, match='capsule'):  # the error lists the known types
        scene_from_dict({'objects': [{'type': 'cone'}]})


def test_unregistered_shape_is_unknown():
    assert 'capsule' not in shape_types()
    with pytest.raises(ConfigError, match="unknown type 'capsule'"):
        scene_from_dict({'objects': [ENTRY]})


def test_register_shape_refuses_clashes_and_non_shapes():
    @dataclass(frozen=True)
    class Other(Shape):
        id: str

    with pytest.raises(ValueError, match='already'):
        register_shape('disc')(Other)
    with pytest.raises(ValueError, match='not a Shape'):
        register_shape('thing')(dict)
    with pytest.raises(ValueError, match='non-empty'):
        register_shape('')
    assert get_shape('disc') is Disc
