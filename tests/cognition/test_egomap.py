import dataclasses

import numpy as np

from hrc_bench.cognition import egomap
from hrc_bench.cognition.raycast2d import make_views

from hrc_bench import plugins

SCENARIOS = plugins.names("scenarios")


def spec_of(sid):
    return plugins.load("scenarios", sid)


def test_cells_round_trip_and_labels():
    spec = spec_of("HRC-S13-v0")
    v = make_views(spec)["human"]
    em = egomap.build(v)
    assert em.label.shape == (160, 160)
    labels = em.labels()
    assert labels[0] == "A1" and labels[-1] == "H8" and len(labels) == 64
    for lab in ("A1", "C4", "H8"):
        assert em.cell_of(em.cell_center(lab)) == lab
    assert em.cell_of((v.pose.x, v.pose.y)) in ("D4", "D5", "E4", "E5")
    ahead = (v.pose.x + 3.5 * np.cos(v.pose.yaw), v.pose.y + 3.5 * np.sin(v.pose.yaw))
    assert em.cell_of(ahead)[1] == "1"  # the agent faces up: straight ahead is the top row


def test_map_comes_from_rays_only():
    spec = spec_of("HRC-S21-v0")
    v = make_views(spec)["human"]
    blind = dataclasses.replace(v, scenario=dataclasses.replace(spec, walls=()))
    np.testing.assert_array_equal(egomap.build(v).label, egomap.build(blind).label)
    lab = egomap.build(v).label
    assert (lab == egomap.OCCUPIED).any() and (lab == egomap.FREE).any() and (lab == egomap.UNKNOWN).any()


def test_render_png():
    spec = spec_of("HRC-S33-v0")
    v = make_views(spec)["g1"]
    img = egomap.render(egomap.build(v), v, np.array([[1.0, 0.0, 0.0], [3.0, 3.4, 1.57]]))
    assert img.shape == (640, 640, 3) and img.dtype == np.uint8
    assert egomap.png_bytes(img)[:4] == b"\x89PNG"
