import cv2

from hrc_bench.cognition.cli import egomap_command


def test_egomap_command_writes_both_agents(tmp_path):
    paths = egomap_command("HRC-S33-v0", tmp_path, provider="vision", t=8.0)
    assert [p.name for p in paths] == ["S33_g1_vision_t8.png", "S33_human_vision_t8.png"]
    for p in paths:
        assert cv2.imread(str(p)).shape == (640, 640, 3)
