import dataclasses

import numpy as np
import pytest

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


def _on_a_wall(spec, pts, tol=0.02):
    from hrc_bench.cognition.footprint import wall_corners
    out = np.zeros(len(pts), bool)
    for w in spec.walls:
        c = wall_corners(w)
        lo, hi = c.min(axis=0) - tol, c.max(axis=0) + tol   # the scenarios' walls are axis-aligned here
        out |= ((pts >= lo) & (pts <= hi)).all(axis=1)
    return out


def test_sensed_own_hits_keep_a_wall_beside_the_formation():
    """S21 with the human level with the lower wall's end: the formation's footprint grown by self_margin takes
    the wall's hits for the formation's own; the hits the view marks as its own (the partner, the object) do
    not, so the wall stays an obstacle in the map."""
    spec = spec_of("HRC-S21-v0")
    v = make_views(spec, (1.6, 0.3, 0.0))["human"]
    ends, hit, own = egomap.ray_hits(v, 0.15, "sensed")
    _, _, own_fp = egomap.ray_hits(v, 0.15, "formation")
    # the 2-D caster marks exactly the hits that are not on a wall
    np.testing.assert_array_equal(own, hit & ~_on_a_wall(spec, ends))
    lost = own_fp & ~own
    assert lost.any() and _on_a_wall(spec, ends[lost]).all()
    for rule, expect in (("sensed", True), ("formation", False)):
        em = egomap.build(v, egomap.EgoMapConfig(own_hits=rule))
        px = np.round(em.world_to_px(ends[lost])).astype(int)
        assert (em.label[px[:, 1], px[:, 0]] == egomap.OCCUPIED).all() == expect, rule
    # a view without marks falls back to the footprint rule
    bare = dataclasses.replace(v, ray_own=None)
    np.testing.assert_array_equal(egomap.ray_hits(bare, 0.15, "sensed")[2], own_fp)
    with pytest.raises(ValueError, match="valid: 'formation', 'sensed'"):
        egomap.ray_hits(v, 0.15, "walls")
