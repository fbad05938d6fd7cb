#!/usr/bin/python3
"""doac's operator pages in a real browser (Debian chromium, headless, driven
by chromium-driver through Debian's python3-selenium).

Flies `doac sim --ui` in real time and checks, in the live page:
  - video frames arrive and change;
  - the state and telemetry update;
  - the gallery shows the simulator's captures;
  - hold without the token is refused (403) and changes nothing;
  - hold with the token (the page's HOLD button) brings the simulated drone's
    commanded velocity to zero within 0.5 s;
then writes the review page of the finished run with `doac review`, opens it
from a file:// URL and checks that it shows every capture. Screenshots of
both pages are kept in WORK_DIR.

Usage: browser_test.py DOAC_BINARY WORK_DIR
Exit 0 pass, 1 fail, 77 skipped (no chromium, chromedriver or selenium).
"""
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

CHROMIUM = shutil.which('chromium') or '/usr/bin/chromium'
CHROMEDRIVER = shutil.which('chromedriver') or '/usr/bin/chromedriver'
SIM_SECONDS = 45   # mission length (real time)
TIMEOUT_S = 90     # for the whole live part


def skip(why):
    print('SKIP: ' + why)
    sys.exit(77)


try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
except ImportError:
    skip('python3-selenium is not installed (apt-get install python3-selenium)')
if not os.path.exists(CHROMIUM) or not os.path.exists(CHROMEDRIVER):
    skip('chromium / chromium-driver not installed (apt-get install chromium chromium-driver)')

failures = []
drivers = []  # quit at exit, whatever happened


def check(ok, what):
    print(('ok   ' if ok else 'FAIL ') + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def wait_for(pred, timeout, step=0.05):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = pred()
        if v:
            return v
        time.sleep(step)
    return pred()


def browser(work):
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ['--headless=new', '--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage',
              '--disable-background-networking', '--disable-component-update', '--disable-sync',
              '--no-first-run', '--window-size=1400,1000',
              '--user-data-dir=' + os.path.join(work, 'chromium-profile')]:
        opts.add_argument(a)
    service = Service(CHROMEDRIVER, log_path=os.path.join(work, 'chromedriver.log'))
    d = webdriver.Chrome(service=service, options=opts)
    drivers.append(d)
    return d


def http(method, url, headers=None):
    req = urllib.request.Request(url, method=method, headers=headers or {}, data=b'' if
                                 method == 'POST' else None)
    try:
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def main():
    doac, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run_dir = os.path.join(work, 'sim')
    cmd = [doac, 'sim', '--scenario', 'herd', '--policy', 'orbit', '--seed', '3',
           '--duration', str(SIM_SECONDS), '--out', run_dir, '--ui', '127.0.0.1:0',
           '--speed', '1']
    print('running: ' + ' '.join(cmd), flush=True)
    sim = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    url_box = {}

    def pump():
        for line in sim.stdout:
            lines.append(line)
            m = re.search(r'(http://127\.0\.0\.1:\d+/\?token=[0-9a-f]+)', line)
            if m and 'url' not in url_box:
                url_box['url'] = m.group(1)
    threading.Thread(target=pump, daemon=True).start()
    driver = None
    try:
        if not check(wait_for(lambda: 'url' in url_box or sim.poll() is not None, 30) and
                     'url' in url_box, 'doac sim --ui printed its URL with the access token'):
            return
        url = url_box['url']
        base, token = url.split('/?token=')
        driver = browser(work)
        driver.set_script_timeout(10)
        t0 = time.monotonic()
        driver.get(url)
        stats = lambda: driver.execute_script('return window.doacStats')

        # Video frames arrive and change.
        s = wait_for(lambda: (lambda x: x if x and len(set(x['frameHashes'])) >= 3 else None)(
            stats()), 20, 0.2)
        check(s is not None, 'video frames arrive and change (%s frames, %s distinct)' % (
            stats()['frames'], len(set(stats()['frameHashes']))))
        natural_width = lambda: driver.execute_script(
            "return document.getElementById('video').naturalWidth")
        img_w = wait_for(lambda: (lambda w: w if w and w > 100 else None)(natural_width()), 5,
                         0.1) or natural_width()
        check(img_w and img_w > 100, 'the video image is shown (%s px wide)' % img_w)

        # State and telemetry update.
        first, frames0 = stats()['lastState'], stats()['frames']
        time.sleep(2.0)
        later, frames1 = stats()['lastState'], stats()['frames']
        print('     the page showed %.1f video frames a second' % ((frames1 - frames0) / 2.0),
              flush=True)
        check(first and later and later['frame'] > first['frame'] and
              later['t'] > first['t'], 'state events keep coming (frame %s -> %s)' % (
                  first and first['frame'], later and later['frame']))
        alt = driver.find_element(By.ID, 'alt').text
        check(re.match(r'^\d+\.\d m$', alt) is not None, 'telemetry shows altitude (%s)' % alt)
        check(driver.find_element(By.ID, 'state').text in
              ('SEARCH', 'ORIENT', 'APPROACH', 'CAPTURE', 'HOLD', 'DONE'),
              'state shows a mission state (%s)' % driver.find_element(By.ID, 'state').text)

        # Captures appear in the gallery (the orbit profile captures within a minute).
        n = wait_for(lambda: len(driver.find_elements(By.CSS_SELECTOR, '#gallery figure.capture')),
                     SIM_SECONDS - (time.monotonic() - t0) - 20, 0.5)
        check(n >= 1, 'the gallery shows the simulator\'s captures (%d)' % n)
        loaded = driver.execute_script(
            "return [...document.querySelectorAll('#gallery figure.capture img')]"
            ".filter(i => i.complete && i.naturalWidth > 0).length")
        check(loaded >= 1, 'gallery images load (%d)' % loaded)
        driver.save_screenshot(os.path.join(work, 'live.png'))

        # Hold without the token: 403 and nothing changes.
        before = json.loads(http('GET', base + '/api/state?token=' + token)[1])
        code, _ = http('POST', base + '/api/hold')
        code2, _ = http('POST', base + '/api/hold', {'Authorization': 'Bearer 0000'})
        check(code == 403 and code2 == 403, 'hold without a valid token is answered 403 (%d, %d)'
              % (code, code2))
        time.sleep(0.6)
        after = json.loads(http('GET', base + '/api/state?token=' + token)[1])
        check(not after['hold_requested'] and not after['holding'] and
              after['frame'] > before['frame'], 'a refused hold changes nothing')

        # Hold with the token, from the page: the commanded velocity is zero within 0.5 s.
        moving = wait_for(lambda: (lambda st: st if any(abs(st['command'][k]) > 1e-6 for k in
                                                        ('forward', 'lateral', 'vertical',
                                                         'yaw_rate')) else None)(
            json.loads(http('GET', base + '/api/state?token=' + token)[1])), 15, 0.05)
        check(moving is not None, 'the drone is being commanded before the hold')
        speed_before = (moving['telemetry'] or {}).get('speed_mps')
        clicked = time.monotonic()
        driver.find_element(By.ID, 'hold').click()

        def zero():
            st = json.loads(http('GET', base + '/api/state?token=' + token)[1])
            c = st['command']
            return st if st['holding'] and all(c[k] == 0 for k in
                                               ('forward', 'lateral', 'vertical',
                                                'yaw_rate')) else None
        held = wait_for(zero, 2.0, 0.02)
        seen_wall, dt_total = time.time(), time.monotonic() - clicked
        # From the page's own click handler (the WebDriver round trip that
        # delivers the click is not doac's; on a loaded machine it alone can
        # take a few hundred ms), and the whole round as a loose bound.
        at = driver.execute_script('return window.doacStats.controlAt.hold')
        dt = seen_wall - at / 1000.0 if at else dt_total
        check(held is not None and dt <= 0.5 and dt_total <= 2.0,
              'hold with the token: zero velocity command %.3f s after the click '
              '(%.3f s with the WebDriver click)' % (dt, dt_total))
        time.sleep(max(0.0, 0.5 - (time.monotonic() - clicked)))
        st = json.loads(http('GET', base + '/api/state?token=' + token)[1])
        print('     drone ground speed %s m/s at the click, %s m/s 0.5 s later (gusts included)' %
              (speed_before, (st['telemetry'] or {}).get('speed_mps')), flush=True)
        time.sleep(1.0)
        st = json.loads(http('GET', base + '/api/state?token=' + token)[1])
        speed = (st['telemetry'] or {}).get('speed_mps')
        check(st['holding'] and st['state'] == 'HOLD' and
              all(st['command'][k] == 0 for k in ('forward', 'lateral', 'vertical', 'yaw_rate')),
              'the mission stays held (state %s, speed %s m/s after 1.5 s)' % (st['state'], speed))
        driver.save_screenshot(os.path.join(work, 'live-hold.png'))
        driver.find_element(By.ID, 'resume').click()
        check(wait_for(lambda: not json.loads(http('GET', base + '/api/state?token=' + token)[1])
                       ['holding'], 2.0, 0.05), 'resume releases the hold')

        # The run ends; the review page of the finished run.
        rc = sim.wait(timeout=max(5, TIMEOUT_S - (time.monotonic() - t0)))
        check(rc == 0, 'doac sim exited 0 (%d)' % rc)
    finally:
        if sim.poll() is None:
            sim.send_signal(signal.SIGINT)
            try:
                sim.wait(timeout=10)
            except subprocess.TimeoutExpired:
                sim.kill()
        with open(os.path.join(work, 'sim.log'), 'w') as f:
            f.writelines(lines)

    records = sorted(glob.glob(os.path.join(run_dir, 'captures', '*.json')))
    review = os.path.join(work, 'review', 'review.html')
    subprocess.run([doac, 'review', run_dir, '--out', review], check=True)
    driver.get('file://' + review)
    shown = wait_for(lambda: driver.execute_script('return window.doacReview'), 10, 0.2)
    cards = driver.find_elements(By.CSS_SELECTOR, '#gallery figure.capture')
    check(shown is not None and len(cards) == len(records) and len(records) >= 1,
          'the review page from file:// shows every capture (%d of %d)' % (len(cards),
                                                                          len(records)))
    loaded = driver.execute_script(
        "return [...document.querySelectorAll('#gallery figure.capture img')]"
        ".filter(i => i.complete && i.naturalWidth > 0).length")
    check(loaded == len(records), 'every capture image loads from disk (%d)' % loaded)
    frames_shown = sorted(int(c.get_attribute('data-frame')) for c in cards)
    frames_recorded = sorted(json.load(open(r))['frame'] for r in records)
    check(frames_shown == frames_recorded, 'the gallery lists the recorded frames')
    check(len(driver.find_elements(By.CSS_SELECTOR, '.mission canvas.timeline')) == 1 and
          len(driver.find_elements(By.CSS_SELECTOR, '.mission .log .event-state')) >= 1,
          'the review page shows the timeline and the state changes')
    driver.save_screenshot(os.path.join(work, 'review.png'))
    if failures:
        print('%d check(s) failed' % len(failures))
        sys.exit(1)
    print('browser test: all checks passed')


if __name__ == '__main__':
    try:
        main()
    finally:
        for d in drivers:
            d.quit()
