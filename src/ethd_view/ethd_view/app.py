"""
``ethd view [BAG]``: the live view window (matplotlib, TkAgg backend).

Without ``BAG`` it shows the graph's topics live (:mod:`ethd_view.live`); with ``BAG`` it
replays the bag (read with the project's reader, :func:`ethd_bag.bag_read.read_recording`)
with play/pause, step buttons and a time slider (keys: space play/pause, left/right step).
``--screenshot PATH`` saves what the window shows (the canvas the Tk window displays) after
``--screenshot-after`` s of data, ``--screenshots N`` times ``--screenshot-interval`` s apart
(or when the time shown reaches each ``--screenshot-at T``; ``PATH`` with ``-0``, ``-1``, ...
before the suffix when there are several), each with ``PATH.json``
beside it (the axes' pixel boxes, the ring's pixel, the time shown, the window's size), then
closes: for tests and documentation.

Errors (no display, no Tk, an unreadable bag) are one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import json
import math
import os
from pathlib import Path
import signal
import sys
import time
from typing import Any

from ethd_device.errors import ConfigError, EthdError
from ethd_view.geometry import default_scene, scene_of_scenario, scene_outlines
from ethd_view.model import Series, Snapshot
from ethd_view.playback import BagFrames, Playback

FRAME_MS = 40   # ms between frames (25 fps)


class ViewError(EthdError):
    """The view cannot start (no display, no Tk)."""


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    """The options and the ``--ros-args ...`` part (given to rclpy)."""
    ros: list[str] = []
    if '--ros-args' in argv:
        i = argv.index('--ros-args')
        argv, ros = argv[:i], argv[i:]
    p = argparse.ArgumentParser(prog='ethd view', description='live view of the graph, or a '
                                'bag replayed: scene, ring, finger, forces, F_t, F_e, β/S')
    p.add_argument('bag', nargs='?', help='replay this bag instead of the live topics')
    p.add_argument('--namespace', default='', metavar='NS',
                   help="the graph's namespace (live; or --ros-args -r __ns:=/NS)")
    p.add_argument('--scene', metavar='FILE',
                   help='scene or scenario YAML to draw the objects from (default: the live '
                        "markers' objects, the bag's scenario, else the paper wall)")
    p.add_argument('--window', type=float, default=10.0, metavar='S',
                   help='seconds of history in the plots (default 10)')
    p.add_argument('--span', type=float, default=100.0, metavar='MM',
                   help='side of the top view in mm (default 100); it re-centres on the ring')
    p.add_argument('--rate', type=float, default=1.0, help='bag: replay rate (default 1)')
    p.add_argument('--start', type=float, default=0.0, metavar='S', help='bag: start time')
    p.add_argument('--paused', action='store_true', help='bag: start paused')
    p.add_argument('--screenshot', metavar='PATH', help='save the window to PATH, then quit')
    p.add_argument('--screenshot-after', type=float, default=2.0, metavar='S',
                   help='seconds of data shown before the first screenshot (default 2)')
    p.add_argument('--screenshots', type=int, default=1, metavar='N',
                   help='how many screenshots (default 1)')
    p.add_argument('--screenshot-interval', type=float, default=1.0, metavar='S',
                   help='seconds between screenshots (default 1)')
    p.add_argument('--screenshot-at', type=float, action='append', default=[], metavar='T',
                   help='instead: a screenshot when the time shown reaches T s (repeatable; '
                        'the same pictures on a fast or a slow machine)')
    args = p.parse_args(argv)
    for name in ('window', 'span', 'rate', 'screenshot_interval'):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            raise ConfigError(f"--{name.replace('_', '-')}: must be > 0, got {v}")
    if not (math.isfinite(args.screenshot_after) and args.screenshot_after >= 0):
        raise ConfigError('--screenshot-after: must be >= 0')
    if args.screenshots < 1:
        raise ConfigError('--screenshots: must be at least 1')
    if args.screenshot_at:
        if sorted(args.screenshot_at) != args.screenshot_at or \
                not all(math.isfinite(v) for v in args.screenshot_at):
            raise ConfigError('--screenshot-at: times must be finite and increasing')
        args.screenshots = len(args.screenshot_at)
    return args, ros


def screenshot_paths(path: str, n: int) -> list[Path]:
    """``PATH`` itself for one shot, else ``stem-0.png``, ``stem-1.png``, ..."""
    p = Path(path)
    return [p] if n == 1 else [p.with_name(f'{p.stem}-{i}{p.suffix or ".png"}')
                               for i in range(n)]


def check_display() -> None:
    """:raises ViewError: no X display to open a window on, or no Tk."""
    if not os.environ.get('DISPLAY'):
        raise ViewError('no display: DISPLAY is not set (on a machine without a screen run '
                        "e.g. 'Xvfb :99 &' and set DISPLAY=:99)")
    try:
        import tkinter  # noqa: F401
    except ImportError:
        raise ViewError('this Python has no Tk (tkinter); Debian: apt-get install '
                        'python3-tk') from None


class BagSource:
    """A bag replayed: its frames, the playback clock and its scene."""

    def __init__(self, path: str, rate: float, start: float, paused: bool) -> None:
        """:raises BagError: the bag cannot be read (one line)."""
        from ethd_bag.bag_read import read_recording
        rec = read_recording(path)
        self.frames = BagFrames.from_recording(rec)
        self.playback = Playback(self.frames.duration, start, not paused, rate)
        self.scene = scene_of_scenario(rec.scenario)
        self.title = f'bag {path}'
        self.has_data = True

    def frame(self, wall_dt: float, span: float) -> tuple[Snapshot, Series]:
        """Advance the clock and take the frame at its time."""
        t = self.playback.advance(wall_dt)
        return self.frames.snapshot(t), self.frames.series(t, span)


class ViewApp:
    """The window: figure, source, timer, controls and screenshots."""

    def __init__(self, args: argparse.Namespace, ros_args: list[str],
                 bag: BagSource | None = None) -> None:
        """Open the window on ``bag``, or on the live topics (``ros_args``)."""
        import matplotlib
        try:
            matplotlib.use('TkAgg')
            import matplotlib.pyplot as plt
        except ImportError as exc:
            raise ViewError(f'cannot use the TkAgg backend: {exc}') from None
        from ethd_view.figure import ViewFigure
        for key, k in (('keymap.back', 'left'), ('keymap.forward', 'right')):
            plt.rcParams[key] = [x for x in plt.rcParams[key] if x != k]
        self.plt = plt
        self.args = args
        self.live: Any = None
        self.bag = bag
        if bag is not None:
            title, scene = bag.title, bag.scene
        else:
            from ethd_view.live import LiveSource
            self.live = LiveSource(ros_args, args.namespace)
            title, scene = f'live: {self.live.topic}', None
        if args.scene:
            from ethd_virtual_env.scene import load_scene
            scene = load_scene(args.scene)
        self.scene = scene or default_scene()
        try:
            self.fig = plt.figure(figsize=(12, 7.2), dpi=100)
        except Exception as exc:  # noqa: BLE001 - TclError: no such display; ImportError
            self.close_source()
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ViewError(f"cannot open a window on DISPLAY={os.environ.get('DISPLAY')}: "
                            f'{first}') from None
        self.fig.canvas.manager.set_window_title(f'ethd view - {title}')
        self.view = ViewFigure(self.fig, span=args.span / 1000.0, window=args.window,
                               controls=self.bag is not None, title=title)
        if self.bag is not None:
            self._controls()
        self.fig.canvas.mpl_connect('key_press_event', self._on_key)
        self.fig.canvas.mpl_connect('close_event', lambda _e: self.close_source())
        self._last = time.monotonic()
        self._data_since: float | None = None
        self._full = True
        self.shots = screenshot_paths(args.screenshot, args.screenshots) \
            if args.screenshot else []
        self._shots_taken = 0
        #: the signal (SIGINT, SIGTERM) that asked the window to close, if one did
        self.stop_signal: int | None = None
        self.timer = self.fig.canvas.new_timer(interval=FRAME_MS)
        self.timer.add_callback(self.tick)
        self.timer.start()

    # --- bag controls ----------------------------------------------------------------------------
    def _controls(self) -> None:
        from matplotlib.widgets import Button, Slider
        pb = self.bag.playback
        r = self.view.control_rects
        self.b_play = Button(self.fig.add_axes(r['play']), 'pause' if pb.playing else 'play')
        self.b_back = Button(self.fig.add_axes(r['back']), '◀')
        self.b_fwd = Button(self.fig.add_axes(r['forward']), '▶')
        self.slider = Slider(self.fig.add_axes(r['slider']), 't (s)', 0.0,
                             max(pb.duration, 1e-6), valinit=pb.t, valfmt='%.3f')
        self.slider.drawon = False   # drawn with the frame (blitted)
        for a in (self.slider.poly, self.slider._handle, self.slider.valtext,
                  self.b_play.label):
            a.set_animated(True)
            self.view.animated.append(a)
        self.b_play.on_clicked(lambda _e: self._toggle())
        self.b_back.on_clicked(lambda _e: pb.step(-1))
        self.b_fwd.on_clicked(lambda _e: pb.step(1))
        self.slider.on_changed(pb.seek)

    def _toggle(self) -> None:
        self.bag.playback.toggle()

    def _on_key(self, event: Any) -> None:
        if self.bag is None:
            return
        pb = self.bag.playback
        actions: dict[str, Callable[[], Any]] = {' ': pb.toggle, 'left': lambda: pb.step(-1),
                                                 'right': lambda: pb.step(1)}
        if event.key in actions:
            actions[event.key]()

    def _sync_controls(self) -> None:
        pb = self.bag.playback
        self.b_play.label.set_text('pause' if pb.playing else 'play')
        if self.slider.val != pb.t:
            self.slider.eventson = False
            self.slider.set_val(pb.t)
            self.slider.eventson = True

    # --- frames ----------------------------------------------------------------------------------
    def tick(self) -> None:
        """One frame: take the source's data, update the artists, draw, maybe a screenshot."""
        if self.stop_signal is not None:  # SIGINT / SIGTERM came: close, draw nothing more
            self.quit()
            return
        now = time.monotonic()
        dt, self._last = now - self._last, now
        shown = bool(self.fig.canvas.get_tk_widget().winfo_ismapped())
        if not shown:
            dt = 0.0   # the replay starts when the window is on the screen
        span = self.args.window
        if self.bag is not None:
            snap, series = self.bag.frame(dt, span)
            self._sync_controls()
            has = True
            markers = None
        else:
            snap, series = self.live.frame(span)
            has = self.live.data.has_data
            markers = self.live.objects()
        objects = markers if markers else scene_outlines(self.scene, snap.ring)
        self._full |= self.view.update(snap, series, objects)
        self.view.render(self._full)
        self._full = False
        if has and self._data_since is None:
            self._data_since = now
        if self.shots and shown and self._data_since is not None:
            if self.args.screenshot_at:
                ready = snap.t >= self.args.screenshot_at[self._shots_taken]
            else:
                ready = now >= self._data_since + self.args.screenshot_after + \
                    self._shots_taken * self.args.screenshot_interval
            if ready:
                self.screenshot(self.shots.pop(0), snap)
                self._shots_taken += 1
                if not self.shots:
                    self.quit()

    def screenshot(self, path: Path, snap: Snapshot) -> None:
        """Save what the window shows (its Agg canvas) and ``PATH.json`` about it."""
        import matplotlib.image as mimage
        import numpy as np
        canvas = self.fig.canvas
        path.parent.mkdir(parents=True, exist_ok=True)
        mimage.imsave(path, np.asarray(canvas.buffer_rgba()))
        widget = canvas.get_tk_widget()
        info = {'t': snap.t, 'status': snap.status_name, 'mode': snap.mode,
                'ring': list(snap.ring), 'ring_pixel': list(self.view.pixel(snap.ring)),
                'regions': self.view.regions(),
                'window': {'mapped': bool(widget.winfo_ismapped()),
                           'width': widget.winfo_width(), 'height': widget.winfo_height()}}
        Path(f'{path}.json').write_text(json.dumps(info, indent=1) + '\n')
        print(f'ethd view: screenshot {path} (t = {snap.t:.3f} s)', flush=True)

    def quit(self) -> None:
        """Close the window (the main loop ends)."""
        self.timer.stop()
        self.plt.close(self.fig)

    def close_source(self) -> None:
        """Stop the live node, if any."""
        if self.live is not None:
            self.live.close()
            self.live = None

    def run(self) -> int | None:
        """
        The Tk main loop, until the window closes (or SIGINT / SIGTERM / SIGHUP).

        :return: the signal that closed it, or None (the window was closed).
        """
        def on_signal(signum: int, _frame: object) -> None:
            # the next frame closes the window: a handler runs between any two bytecodes,
            # closing it from inside a frame's drawing broke that frame
            if self.stop_signal is None:
                self.stop_signal = signum
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            if sig != signal.SIGHUP or signal.getsignal(sig) != signal.SIG_IGN:  # (nohup)
                signal.signal(sig, on_signal)
        try:
            self.plt.show()
        finally:
            self.close_source()
        return self.stop_signal


def main(argv: list[str] | None = None) -> int:
    """
    Run the view; a project error prints one line and returns 2.

    Closed by SIGINT, SIGTERM or SIGHUP it returns 128 + the signal (130, 143, 129).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args, ros = parse_args(argv)
        bag = BagSource(args.bag, args.rate, args.start, args.paused) if args.bag else None
        check_display()
        app = ViewApp(args, ros, bag)
        sig = app.run()
        if sig is not None:  # Ctrl-C 130, SIGTERM 143, as every ethd command
            return 128 + sig
    except EthdError as exc:
        print(f'ethd view: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    return 0


def entry() -> None:
    """Console script ``ros2 run ethd_view view``."""
    sys.exit(main())


if __name__ == '__main__':
    entry()
