#!/usr/bin/env python3
"""The sample campaign's report, rendered by headless Chromium and checked against RESULTS.h5.

Usage: report_in_chromium.py DAMPRIG DATA SCRATCH
       report_in_chromium.py --report DIR RESULTS.h5 SECTION...
Reduces DATA/campaign, characterises its beam, writes `damprig report` into SCRATCH (or takes the
report in DIR, which must hold the sections named), loads index.html in Chromium (`--headless --no-sandbox`, its DOM dumped after load) and checks, against
RESULTS.h5 read here with h5py:
  - the page loads with no console message (it holds no script; a failed load or a bad SVG shows);
  - every section is there, and every figure holds an SVG;
  - every decay's figure draws as many zeta(A) markers as the file holds points of its curve, and
    says so in data-points;
  - the summary's counts and every decay's f_n and zeta (the cells' data-value) are the file's,
    and so are summary.json's.
Exits 77 (skipped) with a message where Chromium is not installed.
"""
import html.parser
import json
import os
import shutil
import subprocess
import sys

import h5py


class Dom(html.parser.HTMLParser):
    """Figures with their SVG, the gnuplot groups' titles and markers, data-key and data-value."""

    def __init__(self):
        super().__init__()
        self.stack = []          # open elements: (tag, attrs)
        self.sections = set()
        self.figures = {}        # id -> {"points", "svg", "caption", "groups": {title: markers}}
        self.keys = {}           # data-key -> text
        self.details = {}        # details id -> [data-value, ...]
        self.text_target = None

    def current(self, tag):
        for t, a in reversed(self.stack):
            if t == tag:
                return a
        return None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        void = tag in ("meta", "br", "img", "hr", "input", "link")
        if tag in ("section", "footer") and "id" in a:
            self.sections.add(a["id"])
        if tag == "figure":
            self.figures[a["id"]] = {"points": int(a["data-points"]), "svg": False, "caption": "",
                                     "groups": {}}
        fig = self.current("figure")
        if fig is not None:
            f = self.figures[fig["id"]]
            if tag == "svg":
                f["svg"] = True
            if tag == "use":
                for t, ga in reversed(self.stack):
                    if t == "g" and "title" in ga:
                        ga["markers"] = ga.get("markers", 0) + 1
                        break
        if "data-key" in a:
            self.text_target = ("key", a["data-key"])
        if tag == "td" and "data-value" in a:
            d = self.current("details")
            if d is not None:
                self.details.setdefault(d["id"], []).append(a["data-value"])
        if not void:
            self.stack.append((tag, a))

    def handle_endtag(self, tag):
        while self.stack:
            t, a = self.stack.pop()
            if t == "g" and "title" in a:
                fig = self.current("figure")
                if fig is not None:
                    # A titled series draws one marker more, its sample in the key.
                    key = 1 if a.get("key_text") == a["title"] else 0
                    self.figures[fig["id"]]["groups"][a["title"]] = a.get("markers", 0) - key
            if t == tag:
                break

    def handle_data(self, data):
        if self.text_target and self.text_target[0] == "key":
            self.keys[self.text_target[1]] = data.strip()
            self.text_target = None
        if not self.stack:
            return
        tag, a = self.stack[-1]
        if tag == "title":
            for t, ga in reversed(self.stack[:-1]):
                if t == "g":
                    ga["title"] = data.strip()
                    break
        elif tag == "tspan":
            for t, ga in reversed(self.stack):
                if t == "g" and "title" in ga:
                    ga["key_text"] = data.strip()
                    break
        elif tag == "figcaption":
            fig = self.current("figure")
            if fig is not None:
                self.figures[fig["id"]]["caption"] += data


def check(report, results, sections, chromium):
    page = os.path.join(report, "index.html")
    size = os.path.getsize(page)
    assert size < 20 * 1024 * 1024, f"the page is {size} bytes"
    run = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu",
                          "--enable-logging=stderr", "--v=0", "--dump-dom",
                          "file://" + os.path.abspath(page)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line]
    assert not console, "console messages:\n" + "\n".join(console)
    dom = Dom()
    dom.feed(run.stdout)

    missing = set(sections) - dom.sections
    assert not missing, f"sections missing: {missing}"
    for fid, f in dom.figures.items():
        assert f["svg"], f"{fid} holds no SVG"

    with h5py.File(results, "r") as h5:
        decays = {name: g for name, g in h5["decays"].items()}
        accepted = [n for n, g in decays.items() if g.attrs["accepted"] > 0.5]
        assert dom.keys["decays"] == str(len(decays)), dom.keys
        assert dom.keys["accepted"] == str(len(accepted)), dom.keys
        assert dom.keys["rejected"] == str(len(decays) - len(accepted)), dom.keys
        checked = 0
        for fid, f in dom.figures.items():
            if not fid.startswith("figure-decay-"):
                continue
            name = f["caption"].split(":")[0]
            points = len(decays[name]["damping_ratio"])
            assert f["points"] == points, (fid, name, f["points"], points)
            markers = f["groups"].get("damping curve zeta(A)")
            assert markers == points, (fid, name, markers, points, f["groups"])
            checked += 1
        assert checked == len(accepted), (checked, len(accepted))
        for name in accepted:
            values = dom.details["decay-" + name]
            a = decays[name].attrs
            # The table's columns: release, end, cycles (text), f_n, zeta, ...
            assert float(values[2]) == float(a["natural_frequency_hz"]), (name, values)
            assert float(values[3]) == float(a["damping_ratio"]), (name, values)
        summary = json.load(open(os.path.join(report, "summary.json")))
        assert summary["decays"]["accepted"] == len(accepted)
        for row in summary["accepted_decays"]:
            a = decays[row["decay"]].attrs
            assert row["damping_ratio"] == float(a["damping_ratio"]), row
            assert row["curve_points"] == len(decays[row["decay"]]["damping_ratio"]), row
    print(f"{page}: {len(accepted)} accepted decays, {len(dom.figures)} figures, {size} bytes, "
          f"sections {', '.join(sorted(dom.sections))}; loaded in Chromium with no console "
          f"message; every count and number is RESULTS.h5's")


def main():
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("skipped: Chromium is not installed (apt-get install chromium)")
        return 77
    if sys.argv[1] == "--report":
        check(sys.argv[2], sys.argv[3], sys.argv[4:], chromium)
        return 0
    damprig, data, scratch = sys.argv[1:4]
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    results = os.path.join(scratch, "results.h5")
    system = os.path.join(scratch, "system.h5")
    report = os.path.join(scratch, "report")
    campaign = os.path.join(data, "campaign", "campaign.toml")
    for command in ([damprig, "reduce", campaign, "-o", results, "--threads", "2"],
                    [damprig, "characterize", campaign, "-o", system],
                    [damprig, "report", results, "--system", system, "-o", report]):
        subprocess.run(command, check=True, capture_output=True)
    check(report, results, ["summary", "zones", "curves", "decays", "system", "provenance"],
          chromium)
    return 0


if __name__ == "__main__":
    sys.exit(main())
