#!/usr/bin/env python3
"""Opens an HTML report in headless Chromium and checks that it renders: no console errors, no
uncaught exceptions, no failed loads, no broken images, and every section id named on the command
line present and visible. Optionally saves a full-page screenshot.

  html_check.py REPORT.html --sections summary,flight,dsm [--screenshot out.png] [--timeout 30]

Exit 0 when all checks pass, 1 when one fails, 77 (ctest's skip code) when chromium is missing.
Talks the DevTools protocol over --remote-debugging-pipe (fd 3 in, fd 4 out; standard library
only), as in the workplace recipe ../shared/recipes/chromium_console_check.py; as root Chromium
needs --no-sandbox, and its stderr carries harmless D-Bus noise, so it is not inspected."""
import argparse, base64, json, os, shutil, subprocess, sys, tempfile, time

ap = argparse.ArgumentParser()
ap.add_argument("html")
ap.add_argument("--sections", default="")
ap.add_argument("--screenshot")
ap.add_argument("--timeout", type=float, default=30)
args = ap.parse_args()
browser = shutil.which("chromium") or shutil.which("chromium-browser")
if not browser:
    print("SKIP: chromium not installed (scripts/install-deps installs it)")
    sys.exit(77)
html = os.path.abspath(args.html)
if not os.path.exists(html):
    print(f"FAIL: {html} does not exist"); sys.exit(1)

to_r, to_w = os.pipe(); from_r, from_w = os.pipe()
profile = tempfile.mkdtemp(prefix="pitlab-chromium.")
def child_fds():
    os.dup2(to_r, 3); os.dup2(from_w, 4)
proc = subprocess.Popen([browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                         "--remote-debugging-pipe", "--user-data-dir=" + profile, "--window-size=1280,900", "about:blank"],
                        preexec_fn=child_fds, pass_fds=(3, 4), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
os.close(to_r); os.close(from_w)
out = os.fdopen(to_w, "wb", buffering=0); inp = os.fdopen(from_r, "rb", buffering=0)
buf = b""; next_id = 0; problems = []

def send(method, params=None, session=None):
    global next_id
    next_id += 1
    msg = {"id": next_id, "method": method, "params": params or {}}
    if session: msg["sessionId"] = session
    out.write(json.dumps(msg).encode() + b"\0")
    return next_id

def recv():
    global buf
    while b"\0" not in buf:
        chunk = inp.read(65536)
        if not chunk: raise EOFError("chromium closed the pipe")
        buf += chunk
    raw, buf = buf.split(b"\0", 1)
    return json.loads(raw)

def handle(m):
    meth, p = m.get("method"), m.get("params", {})
    if meth == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
        problems.append("console.error: " + " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
    elif meth == "Runtime.exceptionThrown":
        d = p["exceptionDetails"]
        problems.append(f"exception: {d.get('exception', {}).get('description', d.get('text'))}")
    elif meth == "Log.entryAdded" and p["entry"]["level"] == "error":
        problems.append(f"log.{p['entry']['source']}: {p['entry']['text']}")
    elif meth == "Network.loadingFailed":
        problems.append(f"load failed: {p.get('errorText')}")
    elif meth == "Network.requestWillBeSent":
        url = p.get("request", {}).get("url", "")
        if url.startswith("http"): problems.append(f"external URL requested (the report must open offline): {url}")

def call(method, params=None, session=None):
    i = send(method, params, session)
    while True:
        m = recv()
        if m.get("id") == i:
            if "error" in m: raise RuntimeError(f"{method}: {m['error']}")
            return m.get("result", {})
        handle(m)

def evaluate(expr, sid):
    return call("Runtime.evaluate", {"expression": expr, "returnByValue": True}, session=sid)["result"].get("value")

loaded = False
try:
    tid = call("Target.createTarget", {"url": "about:blank"})["targetId"]
    sid = call("Target.attachToTarget", {"targetId": tid, "flatten": True})["sessionId"]
    for d in ("Runtime.enable", "Log.enable", "Page.enable", "Network.enable"): call(d, session=sid)
    call("Page.navigate", {"url": "file://" + html}, session=sid)
    deadline = time.time() + args.timeout
    while time.time() < deadline and not loaded:
        m = recv(); handle(m); loaded = m.get("method") == "Page.loadEventFired"
    time.sleep(0.3)
    evaluate("1", sid)  # drains messages logged right after load
    ids = evaluate("Array.from(document.querySelectorAll('section')).filter(s => s.offsetHeight > 0).map(s => s.id)", sid) or []
    broken = evaluate("Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).map(i => i.alt)", sid) or []
    for b in broken: problems.append(f"image did not render: {b}")
    for s in [x for x in args.sections.split(",") if x]:
        if s not in ids: problems.append(f"section '{s}' missing or empty (present: {', '.join(ids)})")
    if args.screenshot:
        h = evaluate("document.documentElement.scrollHeight", sid)
        call("Emulation.setDeviceMetricsOverride", {"width": 1280, "height": int(h), "deviceScaleFactor": 1, "mobile": False}, session=sid)
        shot = call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True}, session=sid)
        with open(args.screenshot, "wb") as f: f.write(base64.b64decode(shot["data"]))
    print(f"sections: {', '.join(ids)}; images: {evaluate('document.images.length', sid)}")
    call("Browser.close")
finally:
    try: proc.wait(timeout=10)
    except subprocess.TimeoutExpired: proc.kill(); proc.wait()
    shutil.rmtree(profile, ignore_errors=True)
if not loaded: problems.append("the page did not finish loading")
for p in problems: print("FAIL:", p)
print("ok" if not problems else f"{len(problems)} problem(s)")
sys.exit(0 if not problems else 1)
