import json

import pytest
import trimesh

from milabot import shapes
from milabot.cli import main
from milabot.structure import Structure

KEYS = (
    "pitch_mm",
    "grid",
    "voxels",
    "mesh_volume_mm3",
    "precision",
    "blocks",
    "block_count",
    "interlock",
    "components",
    "seconds",
    "repairs",
    "overhangs",
    "volume_outside_mm3",
    "volume_missed_mm3",
)


@pytest.fixture
def bench_stl(tmp_path):
    path = tmp_path / "bench.stl"
    shapes.bench().export(path)
    return path


def test_json_and_outputs(tmp_path, bench_stl, capsys):
    out, glb, bom = tmp_path / "s.json", tmp_path / "b.glb", tmp_path / "bom.csv"
    rc = main(["voxelize", str(bench_stl), "--json", "-o", str(out), "--glb", str(glb), "--bom", str(bom)])
    assert rc == 0
    r = json.loads(capsys.readouterr().out)
    for key in KEYS:
        assert key in r
    assert r["grid"] == [12, 4, 8] and r["voxels"] == 192 and r["components"] == 1
    assert r["precision"] == pytest.approx(1.0)
    assert r["block_count"] == sum(r["blocks"].values()) < 192 // 8 + 1
    s = Structure.load(out)
    assert len(s.blocks) == r["block_count"] and s.grid.count == 192
    scene = trimesh.load(glb)
    assert len(scene.geometry) == len(r["blocks"])
    rows = bom.read_text().splitlines()
    assert rows[0].startswith("type,count") and rows[-1].startswith(f"TOTAL,{r['block_count']},192,")


def test_single_type_pattern_drops_voxels(bench_stl, capsys):
    assert main(["voxelize", str(bench_stl), "--json", "--pattern", "2x3x2"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert set(r["blocks"]) == {"2x3x2"}
    assert r["dropped_voxels"] > 0 and r["precision"] < r["unit_precision"]


def test_units_and_summary(tmp_path, capsys):
    path = tmp_path / "cube.stl"
    shapes.box((26.0, 26.0, 26.0)).export(path)
    assert main(["voxelize", str(path), "--units", "cm", "--quiet", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["blocks"] == {"4x2x2": 4}
    assert main(["voxelize", str(path), "--units", "cm"]) == 0
    assert "4 blocks (4 x 4x2x2)" in capsys.readouterr().out


@pytest.mark.parametrize(
    "content, extra, match",
    [
        (b"", [], "empty"),
        (b"solid x\nfacet normal 0 0 1\n", [], "truncated"),
        (b"\x00" * 84 + b"\x01", [], "truncated"),
        (None, ["--pitch", "0"], "pitch"),
        (None, ["--pitch", "-3"], "pitch"),
        (None, ["--pitch", "0.5"], "over the limit"),
        (None, ["--pitch", "1000"], "smaller --pitch"),
        (None, ["--pattern", "5x5x5"], "unknown pattern"),
    ],
)
def test_bad_input_one_line_no_output(tmp_path, capsys, content, extra, match):
    path = tmp_path / "m.stl"
    if content is None:
        shapes.box().export(path)
    else:
        path.write_bytes(content)
    out = tmp_path / "s.json"
    glb = tmp_path / "s.glb"
    rc = main(["voxelize", str(path), "-o", str(out), "--glb", str(glb), *extra])
    err = capsys.readouterr().err
    assert rc == 2
    assert match in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists() and not glb.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["m.stl"]
