"""Pictures of a system's state as RGB arrays (``render_mode="rgb_array"``), drawn with NumPy.

- the DC motor: a disc seen from the shaft's end with a mark at the angle ``α`` (``α = 0``
  straight up, the goal), and a bar under it for the velocity ``α̇`` (right: positive);
- the pendulum swing-up: the rod and its mass at ``α`` (``α = 0`` pointing up) and the same
  velocity bar;
- the car on the hill: the hill ``H(p)`` over ``p ∈ [−1, 1]``, the car at ``(p, H(p))``, the
  top (``p = 1``) marked, and the speed bar; the mountain car likewise on Gymnasium's
  ``sin(3p)`` hill with its flag at ``p = 0.5``;
- the cart-pole: the track, the cart at ``x`` and the pole at ``θ``; the acrobot: its two
  links from the pivot; the robot arm: its two links at the joint angles ``α₁``, ``α₂`` seen
  from above; the double integrator: a mass at ``p`` on a line;
- finite systems: one cell per state — a gridworld's cells where its map puts them (walls
  black), other models in a row (at most 24 states) or a square grid — the current state red,
  terminal states green.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

#: The continuous systems with a picture of their own (any other is drawn as the DC motor).
KINDS = (
    "dc-motor",
    "pendulum",
    "car-on-hill",
    "mountain-car",
    "cart-pole",
    "acrobot",
    "double-integrator",
    "robot-arm",
)

#: Side of the square pictures of continuous systems, in pixels.
SIZE = 256

_BACKGROUND = np.array([255, 255, 255], dtype=np.uint8)
_FREE = np.array([225, 225, 225], dtype=np.uint8)
_WALL = np.array([40, 40, 40], dtype=np.uint8)
_TERMINAL = np.array([80, 170, 90], dtype=np.uint8)
_CURRENT = np.array([210, 50, 40], dtype=np.uint8)
_BODY = np.array([150, 150, 160], dtype=np.uint8)
_MARK = np.array([210, 50, 40], dtype=np.uint8)
_BAR = np.array([60, 90, 200], dtype=np.uint8)


def _canvas(height: int, width: int) -> np.ndarray:
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = _BACKGROUND
    return image


def _segment_mask(
    yy: np.ndarray, xx: np.ndarray, start: Tuple[float, float], end: Tuple[float, float], width: float
) -> np.ndarray:
    """Pixels within ``width / 2`` of the segment from ``start`` to ``end`` (row, column)."""
    (y0, x0), (y1, x1) = start, end
    dy, dx = y1 - y0, x1 - x0
    length2 = dy * dy + dx * dx
    t = np.clip(((yy - y0) * dy + (xx - x0) * dx) / max(length2, 1e-12), 0.0, 1.0)
    distance2 = (yy - (y0 + t * dy)) ** 2 + (xx - (x0 + t * dx)) ** 2
    return distance2 <= (width / 2.0) ** 2


def _velocity_bar(image: np.ndarray, velocity: float, max_velocity: float) -> None:
    """A horizontal bar from the centre, proportional to ``velocity / max_velocity``."""
    height, width, _ = image.shape
    centre = width // 2
    fraction = 0.0 if max_velocity <= 0 else max(-1.0, min(1.0, velocity / max_velocity))
    end = int(round(centre + fraction * (width // 2 - 8)))
    top, bottom = height - 20, height - 10
    image[top:bottom, centre - 1 : centre + 1] = _WALL
    low, high = sorted((centre, end))
    image[top:bottom, low : high + 1] = _BAR


def continuous(
    state: Sequence[float], kind: str, max_velocity: float, size: int = SIZE
) -> np.ndarray:
    """The picture of a continuous system's state ``[α, α̇]`` (``[p, s]`` for the car);
    ``kind`` is ``dc-motor``, ``pendulum`` or ``car-on-hill``."""
    angle, velocity = float(state[0]), float(state[1])
    image = _canvas(size, size)
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float64)
    if kind == "car-on-hill":
        _car(image, yy, xx, angle, size, _hill, (-1.0, 1.0), 1.0)
        _velocity_bar(image, velocity, max_velocity)
        return image
    if kind == "mountain-car":
        _car(image, yy, xx, angle, size, lambda p: 0.45 * math.sin(3 * p) + 0.55, (-1.2, 0.6), 0.5)
        _velocity_bar(image, velocity, max_velocity)
        return image
    if kind == "cart-pole":
        _cart_pole(image, yy, xx, state, size)
        return image
    if kind == "acrobot":
        _acrobot(image, yy, xx, state, size)
        return image
    if kind == "robot-arm":
        # The arm's state is [α₁, α̇₁, α₂, α̇₂]: its links drawn as the acrobot's, angles only.
        _acrobot(image, yy, xx, [state[0], state[2]], size)
        return image
    if kind == "double-integrator":
        row = size * 0.5
        image[_segment_mask(yy, xx, (row, size * 0.08), (row, size * 0.92), 2)] = _WALL
        column = size * 0.5 + angle * size * 0.42
        image[(yy - row) ** 2 + (xx - column) ** 2 <= (size * 0.04) ** 2] = _MARK
        _velocity_bar(image, velocity, max_velocity)
        return image
    centre = (size * 0.45, size * 0.5)
    radius = size * 0.32
    # α = 0 points up; positive angles turn clockwise on the picture.
    tip = (centre[0] - radius * math.cos(angle), centre[1] + radius * math.sin(angle))
    if kind == "pendulum":
        image[_segment_mask(yy, xx, centre, tip, size * 0.03)] = _BODY
        mass = (yy - tip[0]) ** 2 + (xx - tip[1]) ** 2 <= (size * 0.06) ** 2
        image[mass] = _MARK
        hub = (yy - centre[0]) ** 2 + (xx - centre[1]) ** 2 <= (size * 0.025) ** 2
        image[hub] = _WALL
    else:
        disc = (yy - centre[0]) ** 2 + (xx - centre[1]) ** 2 <= radius**2
        image[disc] = _BODY
        image[_segment_mask(yy, xx, centre, tip, size * 0.04)] = _MARK
        goal = _segment_mask(
            yy, xx, (centre[0] - radius - size * 0.06, centre[1]), (centre[0] - radius, centre[1]), 3
        )
        image[goal] = _WALL
    _velocity_bar(image, velocity, max_velocity)
    return image


def _layout(
    num_states: int, state_names: Optional[Sequence[str]]
) -> Tuple[int, int, list, bool]:
    """Rows, columns, the (row, column) of every state and whether they come from a map."""
    if state_names is not None and num_states > 0:
        cells = []
        for name in state_names:
            text = name.strip()
            if not (text.startswith("(") and text.endswith(")") and text.count(",") == 1):
                cells = []
                break
            row, column = text[1:-1].split(",")
            try:
                cells.append((int(row), int(column)))
            except ValueError:
                cells = []
                break
        if cells:
            rows = max(r for r, _ in cells) + 1
            columns = max(c for _, c in cells) + 1
            return rows, columns, cells, True
    if num_states <= 24:
        return 1, num_states, [(0, s) for s in range(num_states)], False
    columns = int(math.ceil(math.sqrt(num_states)))
    rows = int(math.ceil(num_states / columns))
    return rows, columns, [(s // columns, s % columns) for s in range(num_states)], False


def finite(
    state: int,
    num_states: int,
    terminal: Sequence[bool],
    state_names: Optional[Sequence[str]] = None,
    cell: Optional[int] = None,
) -> np.ndarray:
    """The picture of a finite system in ``state``: one cell per state (see the module)."""
    rows, columns, cells, is_map = _layout(num_states, state_names)
    if cell is None:
        cell = max(4, min(48, 480 // max(rows, columns)))
    gap = 1 if cell > 6 else 0
    image = _canvas(rows * cell, columns * cell)
    if is_map:
        image[:] = _WALL  # cells of the map that are no state are walls
    for s, (r, c) in enumerate(cells):
        colour = _CURRENT if s == state else (_TERMINAL if terminal[s] else _FREE)
        image[r * cell + gap : (r + 1) * cell - gap, c * cell + gap : (c + 1) * cell - gap] = colour
    return image


def _hill(p: float) -> float:
    """The car-on-the-hill's ``H(p)`` (Ernst et al. 2005)."""
    return p * p + p if p < 0 else p / math.sqrt(1.0 + 5.0 * p * p)


def _car(image: np.ndarray, yy: np.ndarray, xx: np.ndarray, position: float, size: int,
         height, span: Tuple[float, float], goal: float) -> None:
    """The hill ``height(p)`` over ``span``, the car at ``position`` and the goal's flag."""
    margin = size * 0.08
    grid = np.linspace(span[0], span[1], 81)
    heights = [height(p) for p in grid]
    low, high = min(heights), max(heights)

    def pixel(p: float) -> Tuple[float, float]:
        column = margin + (p - span[0]) / (span[1] - span[0]) * (size - 2 * margin)
        row = size * 0.75 - (height(p) - low) / max(high - low, 1e-12) * (size * 0.55)
        return row, column

    points = [pixel(p) for p in grid]
    for start, end in zip(points, points[1:]):
        image[_segment_mask(yy, xx, start, end, 3)] = _WALL
    top = pixel(goal)
    image[_segment_mask(yy, xx, (top[0] - size * 0.1, top[1]), top, 3)] = _TERMINAL
    row, column = pixel(max(span[0], min(span[1], position)))
    car = (yy - (row - size * 0.03)) ** 2 + (xx - column) ** 2 <= (size * 0.035) ** 2
    image[car] = _MARK


def _cart_pole(image: np.ndarray, yy: np.ndarray, xx: np.ndarray, state: Sequence[float], size: int) -> None:
    """The track over ``x ∈ [−2.4, 2.4]``, the cart and the pole (``θ = 0`` upright)."""
    x, theta = float(state[0]), float(state[2])
    row = size * 0.7
    image[_segment_mask(yy, xx, (row, size * 0.05), (row, size * 0.95), 2)] = _WALL
    column = size * 0.5 + max(-1.0, min(1.0, x / 2.4)) * size * 0.42
    cart = (np.abs(yy - (row - size * 0.03)) <= size * 0.03) & (np.abs(xx - column) <= size * 0.07)
    image[cart] = _BODY
    pivot = (row - size * 0.06, column)
    length = size * 0.4
    tip = (pivot[0] - length * math.cos(theta), pivot[1] + length * math.sin(theta))
    image[_segment_mask(yy, xx, pivot, tip, size * 0.025)] = _MARK


def _acrobot(image: np.ndarray, yy: np.ndarray, xx: np.ndarray, state: Sequence[float], size: int) -> None:
    """The two links hanging from the pivot (``θ₁ = 0`` straight down) and the goal height."""
    theta1, theta2 = float(state[0]), float(state[1])
    pivot = (size * 0.5, size * 0.5)
    length = size * 0.22
    goal_row = pivot[0] - length
    image[_segment_mask(yy, xx, (goal_row, size * 0.1), (goal_row, size * 0.9), 2)] = _TERMINAL
    elbow = (pivot[0] + length * math.cos(theta1), pivot[1] + length * math.sin(theta1))
    tip = (elbow[0] + length * math.cos(theta1 + theta2), elbow[1] + length * math.sin(theta1 + theta2))
    image[_segment_mask(yy, xx, pivot, elbow, size * 0.03)] = _BODY
    image[_segment_mask(yy, xx, elbow, tip, size * 0.03)] = _MARK
    image[(yy - pivot[0]) ** 2 + (xx - pivot[1]) ** 2 <= (size * 0.02) ** 2] = _WALL
