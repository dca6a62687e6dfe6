"""Top-down drawing of the arena, robots coloured by opinion.

The image is drawn with numpy alone (``rgb_array`` needs no extra); the
``human`` mode shows the same image in a pygame window, imported lazily.
Colours: zone A pale blue, zone B pale red (with the tile pattern for the tile
floor), nest grey, the light yellow, beacons as discs behind the walls,
robots blue (opinion A), red (B) or white (undecided), each with a heading tick.
In a scenario (:mod:`swarm_decision_env.tasks.scenarios`) a robot that is not a
voter wears a thick ring: stubborn green, mute purple, motor failure orange,
and a crashed robot is dark grey all over, ring and body.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.constants import ROBOT_RADIUS

if TYPE_CHECKING:
    from swarm_decision_env.world.simulator import World

PIXELS_PER_METRE = 100
MARGIN_M = 0.3
_ZONE_COLOURS = np.array([[200, 200, 200], [190, 210, 250], [250, 200, 195]], np.uint8)
_OPINION_COLOURS = np.array([[250, 250, 250], [40, 90, 220], [220, 50, 40]], np.uint8)
_WALL = np.array([40, 40, 40], np.uint8)
_LIGHT = np.array([250, 220, 40], np.uint8)
_BEACON = np.array([[0, 0, 0], [40, 90, 220], [220, 50, 40]], np.uint8)
_LINK = np.array([120, 200, 120], np.uint8)
_OUTLINE = np.array([30, 30, 30], np.uint8)
ROLE_RINGS: dict[str, np.ndarray] = {
    "stubborn": np.array([20, 170, 60], np.uint8),
    "mute": np.array([150, 60, 190], np.uint8),
    "motor": np.array([240, 140, 20], np.uint8),
    "crashed": np.array([70, 70, 70], np.uint8),
}
"""Ring colour of each scenario role that is not a voter."""


class Renderer:
    """Draws a :class:`World` into an RGB image (and a window in human mode).

    Args:
        config: The env config (arena size, render mode, radio links).
        mode: ``"rgb_array"`` or ``"human"``.
    """

    def __init__(self, config: EnvConfig, mode: str) -> None:
        """Prepare the pixel grid; open no window until the first draw."""
        self.config = config
        self.mode = mode
        self.scale = PIXELS_PER_METRE * 4.0 / max(config.arena_size, 4.0)
        self.extent = config.arena_size / 2.0 + MARGIN_M
        self.size = int(round(2 * self.extent * self.scale))
        centres = (np.arange(self.size) + 0.5) / self.scale - self.extent
        self._x = centres[None, :]
        self._y = centres[::-1, None]  # row 0 is the top of the arena (+y)
        self._window: Any = None
        self._clock: Any = None

    def _to_px(self, xy: np.ndarray) -> np.ndarray:
        col = (xy[..., 0] + self.extent) * self.scale
        row = (self.extent - xy[..., 1]) * self.scale
        return np.stack([row, col], axis=-1)

    def _background(self, world: World) -> np.ndarray:
        half = world.arena.half
        img = np.full((self.size, self.size, 3), 255, np.uint8)
        inside = (np.abs(self._x) <= half) & (np.abs(self._y) <= half)
        zone = world.arena.zone_of(np.stack(np.broadcast_arrays(self._x, self._y), axis=-1))
        img[inside] = _ZONE_COLOURS[zone[inside]]
        tiles = world.floor.tiles
        if tiles is not None:
            n = tiles.shape[0]
            ix = np.clip(((self._x + half) / self.config.tile_size).astype(int), 0, n - 1)
            iy = np.clip(((self._y + half) / self.config.tile_size).astype(int), 0, n - 1)
            value = tiles[iy, ix]
            shade = inside & (zone > 0)
            img[shade] = (img[shade] * (0.55 + 0.45 * value[shade, None])).astype(np.uint8)
        wall = (np.abs(np.abs(self._x) - half) < 0.025) & (np.abs(self._y) <= half + 0.025)
        wall |= (np.abs(np.abs(self._y) - half) < 0.025) & (np.abs(self._x) <= half + 0.025)
        img[wall] = _WALL
        return img

    def _disc(self, img: np.ndarray, centre: np.ndarray, radius: float, colour: np.ndarray) -> None:
        row, col = self._to_px(centre)
        r = radius * self.scale
        r0, r1 = int(max(row - r - 1, 0)), int(min(row + r + 2, self.size))
        c0, c1 = int(max(col - r - 1, 0)), int(min(col + r + 2, self.size))
        if r0 >= r1 or c0 >= c1:
            return
        rr, cc = np.mgrid[r0:r1, c0:c1]
        mask = (rr + 0.5 - row) ** 2 + (cc + 0.5 - col) ** 2 <= r * r
        img[r0:r1, c0:c1][mask] = colour

    def _segments(self, img: np.ndarray, a: np.ndarray, b: np.ndarray, colour: np.ndarray) -> None:
        if a.shape[0] == 0:
            return
        t = np.linspace(0.0, 1.0, int(self.scale * 1.5) + 2)
        pts = a[:, None, :] + (b - a)[:, None, :] * t[None, :, None]
        px = np.rint(self._to_px(pts)).astype(int).reshape(-1, 2)
        ok = (px >= 0).all(axis=1) & (px < self.size).all(axis=1)
        img[px[ok, 0], px[ok, 1]] = colour

    def draw(
        self, world: World, opinions: np.ndarray, roles: list[str] | None = None
    ) -> np.ndarray | None:
        """Draw the current state; return the image in ``rgb_array`` mode.

        Args:
            world: The world to draw.
            opinions: Each robot's declared opinion (0 undecided, 1 A, 2 B).
            roles: Each robot's scenario role (None: every robot a voter).
        """
        img = self._background(world)
        pos = world.positions
        if self.config.render_radio_links:
            indptr, indices = world.radio.links
            nodes = world.node_positions()  # relaying beacons' links too
            src = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))
            keep = src < indices
            self._segments(img, nodes[src[keep]], nodes[indices[keep]], _LINK)
        self._disc(img, world.arena.light, 0.08, _LIGHT)
        for beacon, zone in zip(world.arena.beacons, world.arena.beacon_zone, strict=True):
            self._disc(img, beacon, 0.05, _BEACON[zone])
        outline = _OUTLINE
        names = roles if roles is not None else ["voter"] * len(pos)
        for p, o, role in zip(pos, np.asarray(opinions).tolist(), names, strict=True):
            ring = ROLE_RINGS.get(role)
            if ring is None:
                self._disc(img, p, ROBOT_RADIUS, outline)
                self._disc(img, p, ROBOT_RADIUS * 0.8, _OPINION_COLOURS[o])
            elif role == "crashed":
                self._disc(img, p, ROBOT_RADIUS, ring)
            else:
                self._disc(img, p, ROBOT_RADIUS * 1.25, ring)
                self._disc(img, p, ROBOT_RADIUS * 0.8, _OPINION_COLOURS[o])
        tips = pos + ROBOT_RADIUS * np.column_stack(
            [np.cos(world.headings), np.sin(world.headings)]
        )
        self._segments(img, pos, tips, outline)
        if self.mode == "rgb_array":
            return img
        self._show(img)
        return None

    def _show(self, img: np.ndarray) -> None:
        try:
            import pygame
        except ImportError as err:
            from gymnasium.error import DependencyNotInstalled

            raise DependencyNotInstalled(
                'pygame is not installed: run `pip install "swarm-decision-env[render]"`'
            ) from err
        if self._window is None:
            pygame.init()
            pygame.display.init()
            self._window = pygame.display.set_mode((self.size, self.size))
            pygame.display.set_caption("swarm_decision_v0")
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(np.transpose(img, (1, 0, 2)))
        self._window.blit(surface, (0, 0))
        pygame.event.pump()
        pygame.display.update()
        self._clock.tick(10)

    def close(self) -> None:
        """Close the window, if one is open."""
        if self._window is not None:
            import pygame

            pygame.display.quit()
            pygame.quit()
            self._window = None
