#!/usr/bin/env bash
# The report page in a real browser (headless Chromium, Debian's chromium; the test is
# skipped, status 77, when it is absent): the report of a short coupled run of the demo
# (20 ms, snapshots every 10 ms) loads without a console message (script errors, failed
# loads), every <img> decodes (naturalWidth > 0 after load), every link and image target
# exists (files in the report directory, #anchors in the page), the page carries the case
# parameters, the statistics table, the explanation of the moments and the windows, and
# every figure says what it averaged; a screenshot of the page is not blank.
source "$(dirname "$0")/lib/prelude.bash"
CHROME=${CHROMIUM:-$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)}
if [ -z "$CHROME" ]; then
  echo "skip: no chromium (install Debian's chromium)"
  exit 77
fi
"$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/demo" --set 'time.end=0.02 s' \
  --set 'time.snapshot_interval=0.01 s' >/dev/null 2>"$tmp/err"
rc=$?
check "the demo runs 20 ms" "[ $rc = 0 ]"
[ $rc = 0 ] || { cat "$tmp/err"; exit 1; }
"$SPRAYBED" report "$tmp/demo" -o "$tmp/out" >"$tmp/rep.txt" 2>&1
check "report: no warning on the terminal (one line, the page)" "[ \$(wc -l <'$tmp/rep.txt') = 1 ] && grep -q 'index.html' '$tmp/rep.txt'"
# a copy of the page with a probe that records, after load, each image's decoded width
sed 's|</body>|<script>window.addEventListener("load",function(){var p=document.createElement("pre");p.id="sb-probe";p.textContent=Array.from(document.images).map(function(i){return i.getAttribute("src")+" "+(i.complete?i.naturalWidth:-1)}).join("\\n");document.body.appendChild(p)});</script></body>|' \
  "$tmp/out/index.html" >"$tmp/out/probe.html"
chrome() {
  timeout 90 "$CHROME" --headless --disable-gpu --no-sandbox --no-first-run --disable-extensions \
    --user-data-dir="$tmp/profile" --enable-logging=stderr --v=0 --virtual-time-budget=10000 "$@"
}
chrome --dump-dom "file://$tmp/out/probe.html" >"$tmp/dom.html" 2>"$tmp/chrome.err"
rc=$?
check "chromium loaded the page" "[ $rc = 0 ] && grep -q 'sb-probe' '$tmp/dom.html'"
check "no console message (script error, failed load)" "! grep -q 'CONSOLE' '$tmp/chrome.err'"
grep 'CONSOLE' "$tmp/chrome.err" | head -5
python3 - "$tmp/out" "$tmp/dom.html" <<'PY'
import os, re, sys
from html.parser import HTMLParser
out, dom = sys.argv[1], open(sys.argv[2]).read()
class P(HTMLParser):
    def __init__(s):
        super().__init__(); s.links, s.imgs, s.ids = [], [], set()
    def handle_starttag(s, tag, a):
        a = dict(a)
        if "id" in a: s.ids.add(a["id"])
        if tag == "a" and "href" in a: s.links.append(a["href"])
        if tag == "img": s.imgs.append(a.get("src", ""))
p = P(); p.feed(dom)
bad = []
for t in p.links + p.imgs:
    if t.startswith("#"):
        if t[1:] not in p.ids: bad.append(("anchor", t))
    elif re.match(r"[a-z]+:", t):
        bad.append(("not a file of the report", t))
    elif not os.path.isfile(os.path.join(out, t.split("#")[0])):
        bad.append(("missing", t))
assert not bad, bad
probe = re.search(r'<pre id="sb-probe">(.*?)</pre>', dom, re.S).group(1).strip().splitlines()
widths = {l.rsplit(" ", 1)[0]: int(l.rsplit(" ", 1)[1]) for l in probe}
assert len(widths) == len(p.imgs) >= 5, (widths, p.imgs)
broken = [s for s, w in widths.items() if w <= 0]
assert not broken, ("images that do not decode", broken)
text = re.sub(r"<[^>]+>", " ", dom)
for want in ("Case parameters", "Statistics of the tracked quantities", "population variance",
             "third central moment", "Reading this page", "start-up", "0.02 s"):
    assert want in text, want
notes = re.findall(r'<span class="note">(.*?)</span>', dom, re.S)
figs = len(re.findall(r"<h3 id=", dom))
assert len(notes) == figs and all("window" in n for n in notes), (figs, notes)
print(f"     {len(p.links)} links, {len(p.imgs)} images (decoded widths {sorted(set(widths.values()))}), "
      f"{figs} figures each with its window")
PY
check "every link and image resolves, images decode, tables and explanations present" "[ $? = 0 ]"
chrome --hide-scrollbars --window-size=1280,2400 --screenshot="$tmp/page.png" "file://$tmp/out/index.html" >/dev/null 2>&1
check "a screenshot of the page (not blank)" "[ \$(wc -c <'$tmp/page.png') -gt 50000 ]"
[ -n "${SB_KEEP_SCREENSHOT:-}" ] && cp "$tmp/page.png" "$SB_KEEP_SCREENSHOT"
exit $fail
