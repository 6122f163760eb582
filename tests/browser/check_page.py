#!/usr/bin/env python3
"""Renders an HTML page in headless Chromium and checks it as a reader's browser would show it.

Fails (exit 1, each problem on its own line) on: console errors, uncaught exceptions, failed
loads, any request other than the page itself (the report must be self-contained), broken
images, empty inline SVG, and a page with almost no text. Writes a full-page screenshot.

Chromium is driven over the DevTools protocol on a pipe (--remote-debugging-pipe), with
Python's standard library alone.

    python3 tests/browser/check_page.py PAGE.html --screenshot PAGE.png [--min-text N]
"""

import argparse
import base64
import fcntl
import json
import os
import pathlib
import select
import shutil
import subprocess
import sys
import tempfile
import time

CHECK = r"""
(() => {
  const images = [...document.images];
  const broken = images.filter(i => !i.complete || i.naturalWidth === 0).map(i => i.src);
  const svgs = [...document.querySelectorAll('svg')];
  const empty = svgs.filter(s => {
    const r = s.getBoundingClientRect();
    return s.childElementCount === 0 || r.width < 1 || r.height < 1;
  }).length;
  return JSON.stringify({
    text: document.body ? document.body.innerText.trim().length : 0,
    images: images.length, broken, svgs: svgs.length, emptySvgs: empty,
    title: document.title,
  });
})()
"""


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("check_page: no Chromium found (Debian: apt-get install chromium)")


class Browser:
    """A headless Chromium on a DevTools pipe: commands and the events seen so far."""

    def __init__(self, exe, profile):
        to_child_r, to_child_w = os.pipe()
        from_child_r, from_child_w = os.pipe()
        # Out of the way of fds 3 and 4, where the child expects them.
        high = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (to_child_r, from_child_w)]
        for fd in (to_child_r, from_child_w):
            os.close(fd)

        def wire():
            os.dup2(high[0], 3)
            os.dup2(high[1], 4)

        args = [
            exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-extensions", "--hide-scrollbars", f"--user-data-dir={profile}",
            "--remote-debugging-pipe", "about:blank",
        ]
        self.proc = subprocess.Popen(args, preexec_fn=wire, pass_fds=(3, 4),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for fd in high:
            os.close(fd)
        self.write_fd, self.read_fd = to_child_w, from_child_r
        self.buffer = b""
        self.next_id = 0
        self.events = []

    def _read_message(self, deadline):
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("Chromium did not answer in time")
            ready, _, _ = select.select([self.read_fd], [], [], left)
            if ready:
                chunk = os.read(self.read_fd, 1 << 20)
                if not chunk:
                    raise RuntimeError("Chromium closed the DevTools pipe")
                self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method, params=None, session=None, timeout=30.0):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.write_fd, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method, timeout=30.0):
        deadline = time.monotonic() + timeout
        while not any(e.get("method") == method for e in self.events):
            self.events.append(self._read_message(deadline))

    def close(self):
        try:
            self.send("Browser.close", timeout=5.0)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def check(page, screenshot, min_text):
    url = page.resolve().as_uri()
    problems = []
    with tempfile.TemporaryDirectory() as profile:
        browser = Browser(find_chromium(), profile)
        try:
            target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            for domain in ("Page", "Runtime", "Log", "Network"):
                browser.send(f"{domain}.enable", session=session)
            browser.send("Emulation.setDeviceMetricsOverride",
                         {"width": 1280, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session=session)
            browser.events.clear()
            browser.send("Page.navigate", {"url": url}, session=session)
            browser.wait_for("Page.loadEventFired", timeout=60.0)
            # Late console messages and requests.
            time.sleep(0.5)
            result = browser.send("Runtime.evaluate", {"expression": CHECK, "returnByValue": True}, session=session)
            facts = json.loads(result["result"]["value"])
            metrics = browser.send("Page.getLayoutMetrics", session=session)
            size = metrics.get("cssContentSize") or metrics["contentSize"]
            shot = browser.send("Page.captureScreenshot", {
                "format": "png", "captureBeyondViewport": True,
                "clip": {"x": 0, "y": 0, "width": size["width"], "height": min(size["height"], 16000), "scale": 1},
            }, session=session, timeout=60.0)
            screenshot.write_bytes(base64.b64decode(shot["data"]))
        finally:
            browser.close()
    for e in browser.events:
        method, params = e.get("method"), e.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in params.get("args", []))
            problems.append(f"console error: {text}")
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            problems.append(f"uncaught exception: {details.get('exception', {}).get('description', details.get('text'))}")
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            problems.append(f"browser error: {params['entry'].get('text')} {params['entry'].get('url', '')}".strip())
        elif method == "Network.loadingFailed":
            problems.append(f"failed load: {params.get('errorText')} ({params.get('type')})")
        elif method == "Network.requestWillBeSent":
            requested = params.get("request", {}).get("url", "")
            if requested != url and not requested.startswith("data:"):
                problems.append(f"request beyond the page: {requested}")
    if facts["broken"]:
        problems.append(f"broken images: {', '.join(facts['broken'])}")
    if facts["emptySvgs"]:
        problems.append(f"{facts['emptySvgs']} empty inline SVG of {facts['svgs']}")
    if facts["text"] < min_text:
        problems.append(f"nearly empty page: {facts['text']} characters of text (at least {min_text} expected)")
    return facts, problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page", type=pathlib.Path)
    parser.add_argument("--screenshot", type=pathlib.Path, required=True)
    parser.add_argument("--min-text", type=int, default=500)
    args = parser.parse_args()
    if not args.page.is_file():
        sys.exit(f"check_page: {args.page}: no such file")
    facts, problems = check(args.page, args.screenshot, args.min_text)
    print(f"{args.page}: {facts['text']} characters, {facts['svgs']} inline SVG, "
          f"{facts['images']} images; screenshot {args.screenshot}")
    for p in problems:
        print(f"  problem: {p}")
    if problems:
        print(f"{args.page}: {len(problems)} problem(s)")
        sys.exit(1)
    print(f"{args.page}: passes")


if __name__ == "__main__":
    main()
