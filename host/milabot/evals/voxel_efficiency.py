"""The paper's voxel-efficiency figure: block count and precision per single block type and for the
hierarchical mix (top), and precision against block count (bottom), over one or more meshes.

Precision is the paper's n_voxel * V_voxel / V_mesh with n_voxel the unit voxels the pattern
covers; single types drop what they cannot cover, so their precision falls.
"""

from __future__ import annotations

from pathlib import Path

NAME = "voxel-efficiency"
HELP = "block count and precision per block type and for the hierarchical mix (paper's figure)"


def add_arguments(parser) -> None:
    parser.add_argument("meshes", nargs="+", metavar="MESH", help="mesh files (.stl, .obj, .ply, .off)")
    parser.add_argument("--pitch", type=float, default=65.0, help="unit voxel pitch in mm (default 65)")
    parser.add_argument("--units", default="mm", help="units of the mesh files (default mm)")
    parser.add_argument("--up", default="z", help="up axis of the mesh files (default z)")
    parser.add_argument(
        "--out", default="voxel_efficiency.png", help="PNG to write (default voxel_efficiency.png)"
    )


def table(meshes, pitch: float, units: str = "mm", up: str = "z") -> list[dict]:
    from ..blocking import HIERARCHICAL, SINGLE_PATTERNS, block_structure
    from ..meshio import load_mesh
    from ..voxel import voxelize

    rows = []
    for path in meshes:
        grid, report = voxelize(load_mesh(path, units=units, up=up), pitch_mm=pitch, estimate=False)
        for pattern in (*SINGLE_PATTERNS, HIERARCHICAL):
            s = block_structure(grid, pattern=pattern)
            rows.append(
                {
                    "mesh": Path(path).stem,
                    "pattern": pattern,
                    "blocks": len(s.blocks),
                    "voxels": s.grid.count,
                    "precision": s.grid.count * pitch**3 / report.mesh_volume_mm3,
                }
            )
    return rows


def run(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..blocking.outputs import write_atomic

    rows = table(args.meshes, args.pitch, args.units, args.up)
    print(f"{'mesh':<16} {'pattern':<13} {'blocks':>7} {'voxels':>7} {'precision':>9}")
    for r in rows:
        print(f"{r['mesh']:<16} {r['pattern']:<13} {r['blocks']:>7} {r['voxels']:>7} {r['precision']:>9.3f}")
    meshes = list(dict.fromkeys(r["mesh"] for r in rows))
    patterns = list(dict.fromkeys(r["pattern"] for r in rows))
    fig, (ax_count, ax_pc) = plt.subplots(2, 1, figsize=(8, 9))
    ax_prec = ax_count.twinx()
    for m in meshes:
        mine = [r for r in rows if r["mesh"] == m]
        x = range(len(mine))
        ax_count.plot(x, [r["blocks"] for r in mine], "o-", label=f"{m} count")
        ax_prec.plot(x, [r["precision"] for r in mine], "s--", label=f"{m} precision")
        ax_pc.plot([r["blocks"] for r in mine], [r["precision"] for r in mine], "o:", alpha=0.5, label=m)
        for r in mine:
            style = dict(fontweight="bold") if r["pattern"] == "hierarchical" else {}
            ax_pc.annotate(r["pattern"], (r["blocks"], r["precision"]), fontsize=7, **style)
    ax_count.set_xticks(range(len(patterns)), patterns, rotation=30)
    ax_count.set_yscale("log")
    ax_count.set_ylabel("block count")
    ax_prec.set_ylabel("precision")
    ax_count.legend(loc="upper left", fontsize=7)
    ax_prec.legend(loc="upper right", fontsize=7)
    ax_count.set_title(f"Voxel pattern efficiency at {args.pitch:g} mm")
    ax_pc.set_xscale("log")
    ax_pc.set_xlabel("block count")
    ax_pc.set_ylabel("precision")
    ax_pc.legend(fontsize=7)
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    plt.close(fig)
    write_atomic(args.out, buf.getvalue())
    print(f"wrote {args.out}")
    return 0
