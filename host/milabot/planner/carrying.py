"""Which blocks ride together on one trip (--carry K, 1 to the robot's carriers).

A trip takes the next blocks of the robot's sequence, up to K, as long as each one is ready: its
supports are placed (by this trip before it, or already scheduled). A together-group (an
overhang bridge that only holds once complete) rides whole in one trip; a group larger than K
cannot be built by one robot and is reported. Carriers fill from 1 in placement order.
"""

from __future__ import annotations

from collections.abc import Callable

from .sequence import Analysis


def deps(a: Analysis, bid: int) -> set[int]:
    """Blocks that must be in before `bid` (what it rests on; an overhang's supported neighbour)."""
    out = set(a.rests_on.get(bid, ()))
    if out or a.blocks[bid].origin[2] == 0:
        return out
    g = a.groups.get(bid)
    if g is not None:  # a bridge holds on every block it hangs between
        return set(a.group_border[g])
    anchors = sorted(n for n in a.lateral.get(bid, ()) if a.depth.get(n, 1) == 0)
    return set(anchors[:1])


def next_trip(
    queue: list[int], carry: int, a: Analysis, scheduled: Callable[[int], bool]
) -> tuple[list[int], str]:
    """(blocks for the next trip, reason it stopped short or '') from the front of `queue`."""
    trip: list[int] = []
    i = 0
    while i < len(queue) and len(trip) < carry:
        bid = queue[i]
        g = a.groups.get(bid)
        members = [bid]
        if g is not None:
            members = [m for m in queue[i:] if a.groups.get(m) == g]
            if len(members) > carry:
                return trip, f"group of {len(members)} blocks that must go in together exceeds carry {carry}"
            if len(trip) + len(members) > carry:
                break
        inside = set(trip) | set(members)
        ok = all(all(d in inside or scheduled(d) for d in deps(a, m)) for m in members)
        if not ok:
            break
        trip.extend(members)
        i += len(members)
    return trip, ""
