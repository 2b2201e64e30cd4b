#!/usr/bin/python3
"""The browser panel in a real browser (issue 26): headless Chromium through Selenium opens the
panel of a `hydrosteer run --backend sim` session of the paper's 4.2.3 experiment (the random
external force on) on loopback, and checks that the scope's data advance at >= 20 updates a
second, edits a gain and sees it applied with its tick (and rt_stats.json's gain_changes lists
it at that tick), submits a bad gain and sees the refusal with its reason, injects the fault the
run was started with and sees it latched, clears it, and stops the run from the page. A request
without the token gets 401 and one with a wrong token 403. The screenshot of the panel mid-run
(inside the force's 1.5-4.5 s window) is the test's artefact: OUT/panel_screenshot.png.

Usage: panel_browser_test.py HYDROSTEER_CLI SOURCE_DIR OUT_DIR [SCREENSHOT_COPY]
Exit 77 (ctest: skipped) with a message when Chromium, chromedriver or Selenium is absent.
Bounded: every wait has a deadline; the run it started is stopped (and killed if it must be).
"""
import json
import os
import re
import shutil
import subprocess
import sys
import time
import urllib.error
import urllib.request

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
SKIP = 77
WAIT_S = 60.0  # the longest any single step may take on a loaded host


def skip(why):
    print(f"SKIPPED: {why} (scripts/install-deps.sh installs chromium, chromium-driver and "
          "python3-selenium)")
    sys.exit(SKIP)


try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
except ImportError:
    skip("python3-selenium is not installed")
for tool in (CHROMIUM, CHROMEDRIVER):
    if not os.access(tool, os.X_OK):
        skip(f"{tool} is not installed")


def wait_for(what, predicate, timeout=WAIT_S):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


def http_status(url):
    try:
        with urllib.request.urlopen(url, timeout=10) as reply:
            return reply.status
    except urllib.error.HTTPError as e:
        return e.code


def main():
    cli, source_dir, out_dir = sys.argv[1], sys.argv[2], sys.argv[3]
    screenshot_copy = sys.argv[4] if len(sys.argv) > 4 else None
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(out_dir)
    run_dir = os.path.join(out_dir, "run")
    config = os.path.join(source_dir, "scenarios", "paper_4_2_3_external_disturbance.toml")
    # Until stopped (from the page); the fault is injected only on demand (its start lies far
    # beyond any run). The stall check is relaxed to 1 s so the shared host's scheduling noise
    # does not latch an overrun fault in a test about the page.
    command = [cli, "run", "--config", config, "--backend", "sim", "--duration", "0",
               "--out", run_dir, "--panel", "127.0.0.1:0", "--panel-wait", "60",
               "--set", "supervisor.max_stall_s=1.0",
               # After a clear the controller, reset, catches up with the reference faster
               # than the velocity check allows (as in the control socket's test): off here.
               "--set", "supervisor.max_velocity_m_per_s=0.0",
               "--fault", "sensor_nan:channel=position,start_s=100000,duration_s=0.05"]
    # The browser first: it starts in seconds on a loaded host, and the page must be open while
    # the force acts (1.5-4.5 s of the run).
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu",
                     "--disable-dev-shm-usage", "--window-size=1500,1100",
                     "--no-first-run", "--disable-extensions"):
        options.add_argument(argument)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(WAIT_S)
    driver.get("about:blank")
    run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        url = None
        deadline = time.monotonic() + WAIT_S
        while url is None and time.monotonic() < deadline:
            line = run.stdout.readline()
            if not line:
                break
            print(line, end="")
            match = re.search(r"(http://127\.0\.0\.1:\d+/\?token=[0-9a-f]{64})", line)
            if match:
                url = match.group(1)
        assert url, "the run printed no panel URL"
        base, token = url.split("/?token=")
        with open(os.path.join(run_dir, "panel.token")) as f:
            assert f.read().strip() == token, "the token file differs from the printed token"
        assert os.stat(os.path.join(run_dir, "panel.token")).st_mode & 0o777 == 0o600

        driver.get(url)
        # The token rules, from outside the browser.
        assert http_status(base + "/") == 401, "no token must be 401"
        assert http_status(base + "/?token=" + "0" * 64) == 403, "a wrong token must be 403"
        assert http_status(base + "/dygraph.min.js?token=" + "f" * 64) == 403
        assert http_status(base + "/api/stop?token=" + token) == 405, "GET must never act"
        # One script call per read (each WebDriver round trip is slow on a loaded host).
        text = lambda element_id: driver.execute_script(
            "return document.getElementById(arguments[0]).textContent;", element_id)
        # The whole list, also the lines scrolled out of its box (.text gives only what shows).
        events = lambda: driver.find_element(By.ID, "events").get_attribute("textContent")

        # Mid-run, inside the random force's window (1.5-4.5 s): the test's artefact.
        wait_for("the first samples", lambda: int(text("samples") or 0) > 0)
        wait_for("t >= 3 s", lambda: float(text("scope-t")) >= 3.0, timeout=2 * WAIT_S)
        screenshot = os.path.join(out_dir, "panel_screenshot.png")
        driver.save_screenshot(screenshot)
        print(f"screenshot {screenshot} at t = {text('scope-t')} s")

        # The scope's data advance, at >= 20 updates a second.
        t0, u0, d0, clock0 = (float(text("scope-t")), int(text("updates")), int(text("draws")),
                              time.monotonic())
        time.sleep(3.0)
        t1, u1, d1, clock1 = (float(text("scope-t")), int(text("updates")), int(text("draws")),
                              time.monotonic())
        rate = (u1 - u0) / (clock1 - clock0)
        draw_rate = (d1 - d0) / (clock1 - clock0)
        print(f"scope: t {t0:.2f} -> {t1:.2f} s in {clock1 - clock0:.2f} s, {rate:.1f} updates/s, "
              f"{draw_rate:.1f} redraws/s")
        assert t1 > t0 + 1.0, f"the scope did not advance ({t0} -> {t1} s)"
        assert rate >= 20.0, f"{rate:.1f} updates/s, fewer than 20"
        # The page redraws once per animation frame when data came: what the browser's share of
        # the CPU allows (a loaded host starves it); the data it draws arrive at >= 20/s.
        assert d1 > d0, "the plots were not redrawn"
        assert int(text("ticks")) > 1000
        assert "running" in text("run-state")

        # A gain edit: the running gains with one value changed.
        gains = json.loads(driver.find_element(By.ID, "gain-text").get_attribute("value"))
        entry = gains["controllers"][0]
        key = next(k for k, v in entry.items() if k != "type" and isinstance(v, (int, float))
                   and not isinstance(v, bool) and v > 0)
        good = json.loads(json.dumps(gains))
        good["controllers"][0][key] = entry[key] * 1.25
        set_text = "arguments[0].value = arguments[1];"
        editor = driver.find_element(By.ID, "gain-text")
        driver.execute_script(set_text, editor, json.dumps(good, indent=2))
        driver.find_element(By.ID, "gain-apply").click()
        status = wait_for("the gain change's tick",
                          lambda: re.search(r"applied at tick (\d+)", text("gain-status")))
        applied_tick = int(status.group(1))
        print(f"gain {key}: {entry[key]} -> {good['controllers'][0][key]}, applied at tick {applied_tick}")
        assert json.loads(text("gains-running"))["controllers"][0][key] == good["controllers"][0][key]


        # A bad gain: refused with the reason; the running gains stay.
        bad = json.loads(json.dumps(good))
        bad["controllers"][0][key] = -1.0
        driver.execute_script(set_text, editor, json.dumps(bad))
        driver.find_element(By.ID, "gain-apply").click()
        wait_for("the refusal", lambda: "refused" in (driver.find_element(By.ID, "gain-status")
                                                      .get_attribute("class") or ""))
        refusal = text("gain-status")
        print(f"refusal: {refusal}")
        assert key in refusal, f"the refusal does not name {key}: {refusal}"
        assert json.loads(text("gains-running"))["controllers"][0][key] == good["controllers"][0][key]

        # The fault the run was started with, injected from the page, latched in the page.
        if text("sv-state") != "running":  # the shared host latched something by itself
            driver.find_element(By.ID, "clear-fault").click()
            wait_for("running before the injection", lambda: text("sv-state") == "running")
        driver.find_element(By.ID, "fault-inject").click()
        wait_for("the latched fault", lambda: text("sv-state") == "safe")
        wait_for("the latch in the events", lambda: "fault latched" in events())
        print(f"latched: {text('sv-state')} {text('sv-reason')} {text('sv-tick')}")
        wait_for("the injected fault's end", lambda: "ended" in events())
        driver.find_element(By.ID, "clear-fault").click()
        wait_for("running after the clear", lambda: text("sv-state") == "running")
        wait_for("the clear in the events", lambda: "fault cleared" in events())

        # Stop from the page: the loop ends, the page says so, the run writes its outputs.
        driver.find_element(By.ID, "stop").click()
        wait_for("the page to see the end", lambda: "ended" in text("run-state"))
        rest, _ = run.communicate(timeout=WAIT_S)
        print(rest, end="")
        assert run.returncode == 0, f"run exited {run.returncode}"
        with open(os.path.join(run_dir, "rt_stats.json")) as f:
            stats = json.load(f)
        changes = stats["gain_changes"]
        applied = [c for c in changes if c["outcome"] == "applied"]
        assert len(applied) == 1 and applied[0]["tick"] == applied_tick, changes
        assert any(c["outcome"].startswith("rejected") for c in changes), changes
        assert not os.path.exists(os.path.join(run_dir, "panel.token")), "the token outlived the run"
        if screenshot_copy:
            shutil.copyfile(screenshot, screenshot_copy)
        print("panel browser test: all checks passed")
        return 0
    finally:
        if driver is not None:
            driver.quit()
        if run.poll() is None:
            run.terminate()
            try:
                run.wait(timeout=20)
            except subprocess.TimeoutExpired:
                run.kill()
                run.wait()


if __name__ == "__main__":
    sys.exit(main())
