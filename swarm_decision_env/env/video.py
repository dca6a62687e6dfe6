"""Annotated videos of an episode: frames with a title, a clock, opinion counts, a legend.

The frames are the env's ``rgb_array`` render.

``swarm-decision run --video out.gif`` uses it; so can any script::

    recorder = VideoRecorder(env, frame_every=10, width=640, title="Honey Bee, N = 20")
    run_episode("honey_bee", seed=0, env=env, on_step=recorder.on_step)
    recorder.save("out.gif", fps=10)

Each frame is the arena, scaled to ``width`` pixels, between a header (the
title; the simulated time; how many robots declare A, B or nothing) and a
legend (robot colours, light, beacons, zones). Text is drawn with pygame's
bundled font (the ``render`` extra, like imageio); frame sides are multiples
of 16 pixels, as video codecs want.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.core.constants import OPINION_A, OPINION_B, OPINION_UNDECIDED
from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv
from swarm_decision_env.env.rendering import _BEACON, _LIGHT, _OPINION_COLOURS, _ZONE_COLOURS

MACRO_BLOCK = 16
_INK = (20, 20, 20)
_OUTLINE = (30, 30, 30)


def _round_up(value: int, block: int = MACRO_BLOCK) -> int:
    return -(-value // block) * block


def _colour(rgb: Any) -> tuple[int, int, int]:
    r, g, b = (int(v) for v in rgb)
    return r, g, b


class VideoRecorder:
    """Collects annotated frames of one episode (pass :meth:`on_step` to ``run_episode``).

    Args:
        env: The env, built with ``render_mode="rgb_array"``.
        frame_every: Ticks per frame; the first and the last tick are always kept.
        width: Frame width in pixels, rounded up to a multiple of 16.
        title: The header's first line (strategy, N, R, seed).
    """

    def __init__(
        self, env: SwarmDecisionEnv, frame_every: int = 10, width: int = 640, title: str = ""
    ) -> None:
        import pygame

        if frame_every < 1:
            raise ValueError(f"frame_every={frame_every} is out of range: allowed >= 1")
        if width < 200:
            raise ValueError(f"width={width} is out of range: allowed >= 200")
        self._pg = pygame
        pygame.font.init()
        self.env = env
        self.frame_every = frame_every
        self.width = _round_up(width)
        self.title = title
        self.tps = env.config.ticks_per_second
        self.frames: list[np.ndarray] = []
        self._tick = 0
        self._font = pygame.font.Font(None, max(14, self.width // 28))
        self._small = pygame.font.Font(None, max(12, self.width // 36))
        self._line = self._font.get_linesize()
        self._pad = max(4, self.width // 100)

    def on_step(self, step: BatchStep) -> None:
        """Keep a frame at the first tick, every ``frame_every`` ticks and the last one."""
        if self._tick % self.frame_every == 0 or step.episode is not None:
            frame = self.env.render()
            if frame is not None:
                self.frames.append(self.annotate(frame, self._tick, step.opinion))
        self._tick += 1

    def annotate(self, frame: np.ndarray, tick: int, opinion: np.ndarray) -> np.ndarray:
        """Return ``frame`` (H, W, 3) scaled, with the header and the legend, as uint8."""
        pg = self._pg
        arena = pg.surfarray.make_surface(np.ascontiguousarray(frame.transpose(1, 0, 2)))
        height = round(frame.shape[0] * self.width / frame.shape[1])
        arena = pg.transform.smoothscale(arena, (self.width, height))
        pad, line = self._pad, self._line
        header = 2 * line + 2 * pad
        legend = 2 * self._small.get_linesize() + 2 * pad
        total = _round_up(header + height + legend)
        canvas = pg.Surface((self.width, total))
        canvas.fill((255, 255, 255))
        canvas.blit(self._font.render(self.title, True, _INK), (pad, pad))
        x = self._text(canvas, f"t = {tick / self.tps:7.1f} s", pad, pad + line, self._font)
        counts = np.bincount(np.asarray(opinion, np.int64), minlength=3)
        for code, name in ((OPINION_A, "A"), (OPINION_B, "B"), (OPINION_UNDECIDED, "undecided")):
            x = self._swatch(canvas, x + 3 * pad, pad + line, _OPINION_COLOURS[code], line)
            x = self._text(canvas, f"{name} {counts[code]}", x + pad, pad + line, self._font)
        canvas.blit(arena, (0, header))
        self._legend(canvas, header + height + pad)
        return np.ascontiguousarray(pg.surfarray.array3d(canvas).transpose(1, 0, 2))

    def _text(self, canvas: Any, text: str, x: int, y: int, font: Any) -> int:
        """Draw ``text`` at (x, y); return the x where it ends."""
        surface = font.render(text, True, _INK)
        canvas.blit(surface, (x, y))
        return int(x + surface.get_width())

    def _swatch(self, canvas: Any, x: int, y: int, rgb: Any, line: int, disc: bool = True) -> int:
        """Draw a robot-like disc (or a square) one line high; return the x after it."""
        pg = self._pg
        r = max(3, line // 3)
        centre = (x + r, y + line // 2 - 1)
        if disc:
            pg.draw.circle(canvas, _OUTLINE, centre, r)
            pg.draw.circle(canvas, _colour(rgb), centre, max(1, r - 2))
        else:
            pg.draw.rect(canvas, _colour(rgb), (x, centre[1] - r, 2 * r, 2 * r))
            pg.draw.rect(canvas, _OUTLINE, (x, centre[1] - r, 2 * r, 2 * r), 1)
        return x + 2 * r

    def _legend(self, canvas: Any, y: int) -> None:
        """Two legend lines: what the colours of robots, light and beacons mean; the zones."""
        pad, small = self._pad, self._small
        line = small.get_linesize()
        rows = (
            [("robot: opinion A", _OPINION_COLOURS[OPINION_A], True),
             ("opinion B", _OPINION_COLOURS[OPINION_B], True),
             ("undecided", _OPINION_COLOURS[OPINION_UNDECIDED], True),
             ("light", _LIGHT, True),
             ("beacon A / B", _BEACON[1], True)],
            [("zone A (top)", _ZONE_COLOURS[1], False),
             ("nest", _ZONE_COLOURS[0], False),
             ("zone B (bottom)", _ZONE_COLOURS[2], False)],
        )  # fmt: skip
        for k, items in enumerate(rows):
            x = pad
            for text, rgb, disc in items:
                x = self._swatch(canvas, x, y + k * line, rgb, line, disc)
                if text == "beacon A / B":
                    x = self._swatch(canvas, x + 2, y + k * line, _BEACON[2], line, disc)
                x = self._text(canvas, text, x + pad, y + k * line, small) + 3 * pad

    def save(self, path: str | Path, fps: float = 10.0) -> None:
        """Write the frames to a .gif (imageio) or .mp4 (imageio-ffmpeg) file."""
        import imageio.v2 as imageio

        if not self.frames:
            raise ValueError("no frames recorded: pass on_step to run_episode first")
        frames: list[Any] = list(self.frames)
        if Path(path).suffix.lower() == ".gif":
            imageio.mimsave(path, frames, duration=1000.0 / fps, loop=0)
        else:
            imageio.mimsave(path, frames, fps=fps, macro_block_size=MACRO_BLOCK)
