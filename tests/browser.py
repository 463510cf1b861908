"""A headless Chromium driven over the DevTools protocol on a pipe (``--remote-debugging-pipe``): no driver package,
no port, no browser download; the Debian ``chromium`` package is all it needs.

:func:`find_chromium` locates the browser (``$CHROMIUM``, then ``chromium``, ``chromium-browser``,
``google-chrome`` on the PATH). :class:`Browser` opens pages and reports what a page did: console errors, uncaught
exceptions, failed requests and every request that left the page's own file (:class:`PageRun`).
"""

from __future__ import annotations

import base64
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """The browser executable, or None."""
    env = os.environ.get("CHROMIUM")
    if env:
        return env if Path(env).exists() else shutil.which(env)
    return next((p for p in map(shutil.which, _NAMES) if p), None)


@dataclass
class PageRun:
    """What one page did while it loaded and rendered."""

    url: str
    errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def external_requests(self) -> list[str]:
        """Requests for anything but the page's own file (and inline ``data:`` / ``blob:`` URLs)."""
        return [u for u in self.requests if u != self.url and not u.startswith(("data:", "blob:"))]


class Browser:
    """One headless Chromium process; use as a context manager."""

    def __init__(self, executable: str, *, width: int = 1280, height: int = 900) -> None:
        self.width, self.height = width, height
        self._profile = tempfile.mkdtemp(prefix="refshaper-chromium-")
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def wire():  # in the child: fd 3 is what the browser reads, fd 4 what it writes
            a, b = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [executable, "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader", "--remote-debugging-pipe", f"--user-data-dir={self._profile}",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--disable-sync",
                "--disable-background-networking", "--disable-component-update", "--disable-default-apps",
                "--mute-audio", "--hide-scrollbars", f"--window-size={width},{height}", "about:blank"]
        self._proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, close_fds=False, preexec_fn=wire)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._next = 0
        self._replies: dict[int, dict] = {}
        self._events: queue.Queue = queue.Queue()
        self._cond = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.version = self.call("Browser.getVersion", timeout=30)["product"]

    # --- protocol -------------------------------------------------------------------------------------
    def _read(self) -> None:
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_browser, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._replies[-1] = {"error": {"message": "the browser closed its pipe"}}
                    self._cond.notify_all()
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw)
                if "id" in msg:
                    with self._cond:
                        self._replies[msg["id"]] = msg
                        self._cond.notify_all()
                else:
                    self._events.put(msg)

    def call(self, method: str, params: dict | None = None, *, session: str | None = None, timeout: float = 60.0):
        """Send one command and wait for its reply; raise RuntimeError on a protocol error."""
        self._next += 1
        mid = self._next
        msg = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_browser, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._cond:
            while mid not in self._replies:
                if -1 in self._replies:
                    raise RuntimeError(self._replies[-1]["error"]["message"])
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"{method}: no reply in {timeout:g} s")
                self._cond.wait(left)
            reply = self._replies.pop(mid)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error'].get('message')}")
        return reply.get("result", {})

    # --- pages ----------------------------------------------------------------------------------------
    def open(self, path: Path, *, ready: str, timeout: float = 90.0, query: str = ""):
        """Load ``path`` (with ``?query`` when given) in a new tab and wait until the JavaScript expression ``ready``
        is true; return ``(PageRun, session)``. Every console error, exception, failed request and request is
        recorded from the first byte (the domains are enabled before the page is navigated)."""
        url = Path(path).resolve().as_uri() + (f"?{query}" if query else "")
        run = PageRun(url)
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Network", "Page"):
            self.call(f"{domain}.enable", session=session)
        self.call("Emulation.setDeviceMetricsOverride", {"width": self.width, "height": self.height,
                                                         "deviceScaleFactor": 1, "mobile": False}, session=session)
        while not self._events.empty():
            self._events.get_nowait()
        t0 = time.monotonic()
        self.call("Page.navigate", {"url": url}, session=session)
        loaded = False
        deadline = t0 + timeout
        while time.monotonic() < deadline:
            self._drain(run, session)
            if loaded and self.evaluate(session, f"Boolean({ready})"):
                break
            loaded = loaded or self._loaded
            time.sleep(0.1)
        else:
            run.errors.append(f"not ready within {timeout:g} s: {ready}")
        time.sleep(0.5)  # late errors of the first frames
        self._drain(run, session)
        run.seconds = time.monotonic() - t0
        return run, session

    _loaded = False

    def _drain(self, run: PageRun, session: str) -> None:
        while True:
            try:
                ev = self._events.get_nowait()
            except queue.Empty:
                return
            if ev.get("sessionId") != session:
                continue
            m, p = ev.get("method"), ev.get("params", {})
            if m == "Page.loadEventFired":
                self._loaded = True
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
                run.errors.append(f"console.{p['type']}: {text}")
            elif m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                run.errors.append(f"exception: {d.get('exception', {}).get('description') or d.get('text')}")
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                e = p["entry"]
                run.errors.append(f"log ({e.get('source')}): {e.get('text')} {e.get('url', '')}".strip())
            elif m == "Network.loadingFailed":
                run.errors.append(f"request failed: {p.get('errorText')} ({p.get('type')})")
            elif m == "Network.requestWillBeSent":
                run.requests.append(p.get("request", {}).get("url", ""))

    def evaluate(self, session: str, expression: str):
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True}, session=session)
        return r.get("result", {}).get("value")

    def screenshot(self, session: str, path: Path, *, clip: dict | None = None) -> Path:
        """A PNG of the page region ``clip`` ({x, y, width, height} in page pixels; default the viewport)."""
        params: dict = {"format": "png"}
        if clip is not None:
            params.update(clip={**clip, "scale": 1}, captureBeyondViewport=True)
        data = self.call("Page.captureScreenshot", params, session=session)["data"]
        Path(path).write_bytes(base64.b64decode(data))
        return Path(path)

    def element_box(self, session: str, selector: str) -> dict:
        """The page-coordinates box of the first element matching ``selector``."""
        js = (f"(() => {{ const r = document.querySelector({json.dumps(selector)}).getBoundingClientRect(); "
              "return {x: r.left + window.scrollX, y: r.top + window.scrollY, width: r.width, height: r.height}; })()")
        return self.evaluate(session, js)

    def close(self) -> None:
        try:
            self.call("Browser.close", timeout=10)
        except Exception:  # noqa: BLE001 - closing anyway
            pass
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        for fd in (self._to_browser, self._from_browser):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
