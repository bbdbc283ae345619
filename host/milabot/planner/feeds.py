"""Feeds on the floor and the partition of blocks among them (the paper's rule).

Each robot has its own feed by default: feeds sit outside the structure, on its four sides in
turn (-y, +y, -x, +x; -x, +x first when the footprint is longer along x), several per side
when there are more than four robots, each beside the lane its stair will take. Blocks go to
the nearest feed by Manhattan distance (block centre to feed cell); ties alternate between the
tied feeds. In shared-feed mode several robots draw from one feed and its blocks are split among
them into contiguous sectors around the feed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import MilabotError

# Side: (axis of the face normal, direction). The face is the structure's bounding box side.
SIDES = ((1, -1), (1, 1), (0, -1), (0, 1))  # -y, +y, -x, +x
LANE_WIDTH = 4  # a stair lane is 4 voxels wide (a 4x2x2 laid across it)


@dataclass
class Feed:
    id: str
    cell: tuple[int, int]  # structure-grid coordinates (may be negative: outside the grid)
    side: int = -1  # index into SIDES, -1 when given by the user
    lane: tuple[int, int] = (0, 0)  # lateral range [lo, hi) of the stair lane (default feeds)
    robots: list[str] = field(default_factory=list)


def side_order(nx: int, ny: int) -> tuple[int, ...]:
    """Indices into SIDES in the order default feeds take them: the two short faces first on a
    footprint longer along x (a bench: one robot per end, its stair lane against the leg there;
    a lane on a long face could sit in the gap between legs, out of reach of both), else
    -y, +y, -x, +x."""
    return (2, 3, 0, 1) if nx > ny else (0, 1, 2, 3)


def default_feeds(count: int, nx: int, ny: int, gap: int = 1) -> list[Feed]:
    """`count` feeds around an nx by ny footprint, `gap` cells off the face."""
    per_side = math.ceil(count / 4)
    feeds = []
    order = side_order(nx, ny)
    for r in range(count):
        side = order[r % 4]
        slot = r // 4
        axis, sign = SIDES[side]
        length = nx if axis == 1 else ny  # the face runs along the other axis
        if per_side > 1 and length < per_side * (LANE_WIDTH + 2):
            raise MilabotError(
                f"{count} robots need {per_side} stair lanes on a side of {length} voxels "
                f"(each needs {LANE_WIDTH + 2}); use fewer robots, --feeds, or --shared-feed"
            )
        centre = int(round((slot + 0.5) * length / per_side))
        lo = max(0, centre - LANE_WIDTH // 2)
        lo = max(0, min(lo, length - LANE_WIDTH))
        lane = (lo, lo + LANE_WIDTH)
        lat = lane[1] + 1  # beside the lane (past the face's end when the face is narrower)
        if axis == 1:
            y = -1 - gap if sign < 0 else ny + gap
            cell = (lat, y)
        else:
            x = -1 - gap if sign < 0 else nx + gap
            cell = (x, lat)
        feeds.append(Feed(f"feed{r + 1}", cell, side, lane))
    return feeds


def parse_feeds(text: str) -> list[Feed]:
    """'x,y;x,y' (structure-grid floor cells) -> feeds."""
    feeds = []
    for n, part in enumerate(p for p in text.split(";") if p.strip()):
        try:
            x, y = (int(v) for v in part.split(","))
        except ValueError:
            raise MilabotError(f"--feeds entry {part!r} is not 'x,y' (two integers)") from None
        feeds.append(Feed(f"feed{n + 1}", (x, y)))
    if not feeds:
        raise MilabotError("--feeds names no feed")
    return feeds


def check_feeds(feeds: list[Feed], footprint: np.ndarray) -> None:
    """Feeds must be outside the structure's footprint (an (nx, ny) bool array)."""
    nx, ny = footprint.shape
    bad = []
    for f in feeds:
        x, y = f.cell
        if 0 <= x < nx and 0 <= y < ny and footprint[x, y]:
            bad.append(f"{f.id} at {list(f.cell)}")
    if bad:
        raise MilabotError(f"feeds inside the structure: {', '.join(bad)}")


def partition(centres: np.ndarray, feeds: list[Feed]) -> np.ndarray:
    """Index of the feed each block goes to: nearest by Manhattan distance, ties alternate.

    `centres` is (n, 2) block centres in the structure grid (cells, continuous).
    """
    cells = np.array([[f.cell[0] + 0.5, f.cell[1] + 0.5] for f in feeds])
    dist = np.abs(centres[:, None, :] - cells[None, :, :]).sum(axis=2)
    best = dist.min(axis=1, keepdims=True)
    tied = np.isclose(dist, best)
    out = np.argmax(tied, axis=1)
    counters: dict[tuple[int, ...], int] = {}
    for i in np.nonzero(tied.sum(axis=1) > 1)[0]:
        key = tuple(np.nonzero(tied[i])[0].tolist())
        n = counters.get(key, 0)
        out[i] = key[n % len(key)]
        counters[key] = n + 1
    return out


def split_shared(centres: np.ndarray, feed: Feed, robots: int) -> np.ndarray:
    """Robot index (0..robots-1) for blocks sharing one feed: equal sectors by angle."""
    if robots <= 1 or len(centres) == 0:
        return np.zeros(len(centres), dtype=int)
    ang = np.arctan2(centres[:, 1] - feed.cell[1] - 0.5, centres[:, 0] - feed.cell[0] - 0.5)
    order = np.argsort(ang, kind="stable")
    out = np.empty(len(centres), dtype=int)
    out[order] = (np.arange(len(centres)) * robots) // len(centres)
    return out
