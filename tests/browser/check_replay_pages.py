#!/usr/bin/env python3
"""The replay pages in a real browser (CTest label `browser`).

Runs worlds_tour to write the replay pages of the three Bullet worlds, then opens each in
headless Chromium and checks, as a user would see it:
  * the page reports no JavaScript error: its #status element (read with --dump-dom) says
    "ok renderer=webgl" or "ok renderer=canvas", never "error: ...";
  * the scene has drawn: in a screenshot, the 3D view is not blank and holds the world's own
    colours (the door's wooden leaf and blue hand, the red heavy block, the orange valve);
  * the time slider moves the world: the view at ?t=0 and at ?t=1 differ.
Each page is checked with three.js (WebGL through SwiftShader) and with the page's canvas
renderer (?renderer=canvas), the fallback for a machine without libjs-three or WebGL.

Only Python's standard library: zlib decodes the screenshots (a PNG decoder of ~30 lines). With
chromedriver (Debian: chromium-driver) one browser serves every page over WebDriver's HTTP
protocol; without it each look starts Chromium anew from its command line, several times slower.
Exit status 77 (CTest's SKIP_RETURN_CODE) when no Chromium is installed.

  check_replay_pages.py --worlds-tour PATH --out DIR
"""
import argparse
import base64
import json
import os
import re
import shutil
import socket
import struct
import subprocess
import sys
import time
import urllib.request
import zlib

SKIP = 77
# The window shows the heading, the 3D view and its controls; the view is the page's left column
# (the legend on the right, mostly out of the window, holds colour swatches too).
WINDOW = (760, 540)
VIEW_X, VIEW_ROWS = 740, (60, 520)
BACKGROUND = [(243, 245, 248), (255, 255, 255)]

# Per page: colours the world must show (RGB in [0, 1], as the world describes its parts).
PAGES = {
    "door_positive": {"door leaf": (0.72, 0.52, 0.32), "hand": (0.2, 0.45, 0.9)},
    "door_negative": {"door leaf": (0.72, 0.52, 0.32), "hand": (0.2, 0.45, 0.9)},
    "blocks_positive": {"heavy block": (0.85, 0.2, 0.15), "light block": (0.95, 0.8, 0.3)},
    "blocks_negative": {"heavy block": (0.85, 0.2, 0.15), "light block": (0.95, 0.8, 0.3)},
    "valve_positive": {"valve": (0.9, 0.45, 0.1), "finger": (0.25, 0.45, 0.85)},
    "valve_negative": {"valve": (0.9, 0.45, 0.1), "finger": (0.25, 0.45, 0.85)},
}


def read_png(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB or RGBA, non-interlaced PNG."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(path + ": not a PNG")
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError("%s: unsupported PNG (depth %d, colour type %d, interlace %d)" % (path, depth, colour, interlace))
    bpp = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), width * bpp
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if kind == 2:  # Up: no dependence along the row
            line = bytearray((a + b) & 255 for a, b in zip(line, previous))
        elif kind:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                up, up_left = previous[i], previous[i - bpp] if i >= bpp else 0
                if kind == 1:
                    line[i] = (line[i] + left) & 255
                elif kind == 3:
                    line[i] = (line[i] + (left + up) // 2) & 255
                else:
                    p = left + up - up_left
                    pa, pb, pc = abs(p - left), abs(p - up), abs(p - up_left)
                    line[i] = (line[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else up_left)) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(width)])
        previous = line
    return width, height, rows


def chroma(rgb):
    s = sum(rgb)
    return (rgb[0] / s, rgb[1] / s) if s else (1 / 3, 1 / 3)


def looks_like(pixel, colour):
    """A pixel of a lit part of this colour: the same chromaticity (shading scales all three)."""
    if sum(pixel) < 60 or max(pixel) - min(pixel) < 25:  # too dark or grey to say
        return False
    a, b = chroma(pixel), chroma(colour)
    return abs(a[0] - b[0]) < 0.035 and abs(a[1] - b[1]) < 0.035


def view_pixels(rows):
    """The 3D view's pixels, every other one in both directions (plenty to judge by)."""
    return [p for row in rows[VIEW_ROWS[0]:VIEW_ROWS[1]:2] for p in row[:VIEW_X:2]]


BROWSER_ARGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                "--hide-scrollbars", "--window-size=%d,%d" % WINDOW]
STATUS_SCRIPT = "var s = document.getElementById('status'); return s ? s.textContent : '(no #status element)';"


class CommandLineBrowser:
    """A fresh Chromium per look: --dump-dom for the status, --screenshot for a picture."""
    name = "chromium command line"

    def __init__(self, binary):
        self.binary = binary

    def run(self, args):
        return subprocess.run([self.binary] + BROWSER_ARGS + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              timeout=90, text=True).stdout

    def status(self, url):
        m = re.search(r'<p id="status"[^>]*>([^<]*)<', self.run(["--dump-dom", url]))
        return m.group(1) if m else "(no #status element)"

    def screenshot(self, url, png):
        self.run(["--screenshot=" + png, url])

    def close(self):
        pass


class WebDriverBrowser:
    """One Chromium driven by chromedriver over WebDriver's HTTP protocol (W3C)."""
    name = "chromedriver"

    def __init__(self, driver, binary):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.base = "http://127.0.0.1:%d" % port
        self.process = subprocess.Popen([driver, "--port=%d" % port], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            try:
                if self.call("GET", "/status")["value"]["ready"]:
                    break
            except OSError:
                time.sleep(0.1)
        options = {"binary": binary, "args": BROWSER_ARGS}
        caps = {"capabilities": {"alwaysMatch": {"browserName": "chrome", "goog:chromeOptions": options}}}
        self.session = "/session/" + self.call("POST", "/session", caps)["value"]["sessionId"]

    def call(self, method, path, body=None):
        data = json.dumps(body).encode() if body is not None else None
        request = urllib.request.Request(self.base + path, data=data, method=method,
                                         headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(request, timeout=90) as r:
            return json.loads(r.read())

    def go(self, url):
        self.call("POST", self.session + "/url", {"url": url})

    def status(self, url):
        self.go(url)
        return self.call("POST", self.session + "/execute/sync", {"script": STATUS_SCRIPT, "args": []})["value"]

    def screenshot(self, url, png):
        self.go(url)
        with open(png, "wb") as f:
            f.write(base64.b64decode(self.call("GET", self.session + "/screenshot")["value"]))

    def close(self):
        try:
            self.call("DELETE", self.session)
        finally:
            self.process.terminate()
            self.process.wait(timeout=30)


def check_page(browser, page, colours, out, renderer):
    problems = []
    suffix = "&renderer=canvas" if renderer == "canvas" else ""
    url = "file://" + page
    status = browser.status(url + "?t=0" + suffix)
    if not status.startswith("ok renderer="):
        return ["status says '%s'" % status], status
    if renderer == "canvas" and status != "ok renderer=canvas":
        problems.append("asked for the canvas renderer, got '%s'" % status)
    name = os.path.splitext(os.path.basename(page))[0]
    shots = []
    for t in ("0", "1"):
        png = os.path.join(out, "%s_%s_t%s.png" % (name, renderer, t))
        if os.path.exists(png):
            os.remove(png)
        browser.screenshot(url + "?t=" + t + suffix, png)
        if not os.path.exists(png):
            return problems + ["no screenshot at t=" + t], status
        shots.append(view_pixels(read_png(png)[2]))
    first, last = shots
    drawn = sum(1 for p in last if p not in BACKGROUND and max(abs(p[k] - BACKGROUND[0][k]) for k in range(3)) > 12)
    if drawn < 0.05 * len(last):
        problems.append("the view is blank: %d of %d pixels differ from the background" % (drawn, len(last)))
    for part, colour in colours.items():
        rgb = tuple(int(255 * c) for c in colour)
        n = max(sum(1 for p in shot if looks_like(p, rgb)) for shot in shots)
        if n < 10:
            problems.append("no %s colour in the view (%d pixels)" % (part, n))
    changed = sum(1 for a, b in zip(first, last) if max(abs(a[k] - b[k]) for k in range(3)) > 24)
    if changed < 0.002 * len(first):
        problems.append("the view at t=0 and at t=1 is the same picture (%d pixels differ)" % changed)
    return problems, status + ", %d%% drawn, %d pixels moved" % (100 * drawn // len(last), changed)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds-tour", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    binary = next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)
    if not binary:
        print("browser test skipped: no chromium on PATH (Debian: apt-get install chromium)")
        return SKIP
    start = time.time()
    os.makedirs(args.out, exist_ok=True)
    tour = subprocess.run([args.worlds_tour, "--out", args.out], stdout=subprocess.PIPE, text=True)
    if tour.returncode != 0:
        print("worlds_tour failed:\n" + tour.stdout)
        return 1
    driver = shutil.which("chromedriver")
    browser = WebDriverBrowser(driver, binary) if driver else CommandLineBrowser(binary)
    print("browser: %s (%s)" % (binary, browser.name))
    failures = 0
    try:
        for name, colours in PAGES.items():
            page = os.path.abspath(os.path.join(args.out, "replays", name + ".html"))
            for renderer in ("default", "canvas"):
                problems, status = check_page(browser, page, colours, args.out, renderer)
                print("%-16s %-8s %s%s" % (name, renderer, "FAIL " if problems else "ok   ", status))
                for p in problems:
                    print("    " + p)
                failures += bool(problems)
    finally:
        browser.close()
    print("%d of %d page checks failed, %.0f s; screenshots in %s" % (failures, 2 * len(PAGES), time.time() - start, args.out))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
