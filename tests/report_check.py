"""Open a self-contained Snakemake HTML report in headless Chromium and list what is broken.

Helper module for the tests (``tests/test_report_check.py``, the integration test): it is not
a test file itself. Needs Debian's ``chromium`` and ``chromium-driver`` (``.ci/install_browser.sh``)
and the ``selenium`` package.

:func:`check_report` loads the page, waits for the report's React app to render, then walks
every result entry the way a reader would: every category and subcategory, the information
panel of every result (its caption), and the content view of every image, HTML or PDF result.
At every step it collects

* JavaScript errors: uncaught exceptions, unhandled promise rejections, ``console.error``
  calls (recorded by a script injected before any page script runs) and SEVERE entries of
  the browser log (which also carries resources that failed to load);
* broken images: every ``<img>`` that has finished loading with ``naturalWidth == 0``, or
  that has not finished within the timeout;
* links to missing targets: ``#id`` without such an element, ``javascript:`` links that
  call an undefined function or name a result/category the report does not have, ``file:``
  (and relative) links to files that do not exist, ``data:`` URIs that do not decode or are
  empty. ``http(s)``/``mailto`` links are not followed (the check runs offline);
* docutils "System Message" blocks in a rendered caption (an RST error such as an unknown
  link target, which docutils reports inside the text instead of failing).

Each problem is one line naming what and where; an empty list means the report is fine.
"""

from __future__ import annotations

import base64
import binascii
import contextlib
import html
import json
import os
import re
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlparse

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)

# Installed before any page script: records errors the page raises or logs.
# (This literal and _SCAN are split mid-line only to keep within 100 columns; the pieces
# concatenate to the script unchanged.)
_ERROR_HOOK = (
    r"""
(function () {
  window.__reportErrors = [];
  function text(x) {
    try { return (x && x.stack) ? String(x.stack).split('\n')[0] : """
    r"""(typeof x === 'string' ? x : JSON.stringify(x)); }
    catch (e) { return String(x); }
  }
  window.addEventListener('error', function (ev) {
    if (ev.target && ev.target !== window && ev.target.tagName) {
      // broken <img> are reported by the image scan, with their name
      if (ev.target.tagName.toLowerCase() !== 'img') {
        window.__reportErrors.push('resource failed to load: <' + """
    r"""ev.target.tagName.toLowerCase() + '> ' +
          String(ev.target.src || ev.target.href || '').slice(0, 120));
      }
    } else {
      window.__reportErrors.push('uncaught error: ' + (ev.message || text(ev.error)) +
        (ev.filename ? ' (' + String(ev.filename).slice(0, 80) + ':' + ev.lineno + ')' : ''));
    }
  }, true);
  window.addEventListener('unhandledrejection', function (ev) {
    window.__reportErrors.push('unhandled promise rejection: ' + text(ev.reason));
  });
  var orig = console.error;
  console.error = function () {
    var parts = [];
    for (var i = 0; i < arguments.length; i++) parts.push(text(arguments[i]));
    window.__reportErrors.push('console.error: ' + parts.join(' ').slice(0, 300));
    return orig.apply(console, arguments);
  };
})();
"""
)

# Collects the state of the page: images, links, captions shown.
_SCAN = (
    r"""
var out = {images: [], links: [], messages: []};
var imgs = document.querySelectorAll('img');
for (var i = 0; i < imgs.length; i++) {
  var im = imgs[i];
  out.images.push({src: String(im.currentSrc || im.src || '').slice(0, 200), complete: im.complete,
                   naturalWidth: im.naturalWidth, alt: im.alt || ''});
}
var as = document.querySelectorAll('a[href]');
for (var j = 0; j < as.length; j++) {
  var a = as[j];
  out.links.push({raw: a.getAttribute('href'), resolved: a.href, """
    r"""text: (a.textContent || '').trim().slice(0, 60)});
}
var sys = document.querySelectorAll('.system-message');
for (var k = 0; k < sys.length; k++) {
  var t = sys[k].querySelector('.system-message-title');
  var all = sys[k].textContent || '', title = t ? (t.textContent || '') : '';
  out.messages.push({title: title, body: all.replace(title, '')});
}
return out;
"""
)


def browser_available() -> bool:
    """True when Chromium, its WebDriver and the selenium package are installed."""
    if not (shutil.which("chromium") or os.path.exists(CHROMIUM)):
        return False
    if not (shutil.which("chromedriver") or os.path.exists(CHROMEDRIVER)):
        return False
    try:
        import selenium  # noqa: F401 - only probes that selenium is installed
    except ImportError:
        return False
    return True


def _driver(user_data_dir: str, timeout_s: float) -> Any:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = shutil.which("chromium") or CHROMIUM
    for flag in CHROMIUM_FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={user_data_dir}")
    opts.add_argument("--window-size=1400,1000")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = Service(executable_path=shutil.which("chromedriver") or CHROMEDRIVER)
    drv = webdriver.Chrome(options=opts, service=service)
    # the browser's own command timeouts never below 30 s: chromedriver applies the page-load
    # timeout to every DevTools command too, and a busy machine's renderer can take over 1 s
    # to answer one (a check with timeout_s=1 then failed on a CDP call, not on the page);
    # how long the app may take to render is timeout_s, waited for by _wait/_settle
    drv.set_page_load_timeout(max(timeout_s, 30.0))
    drv.set_script_timeout(max(timeout_s, 30.0))
    return drv


def _wait(drv: Any, script: str, timeout_s: float, poll_s: float = 0.05) -> bool:
    """Poll ``script`` (a JS expression's body returning a truthy value) until true or timeout."""
    end = time.monotonic() + timeout_s
    while True:
        try:
            if drv.execute_script(script):
                return True
        except Exception:  # page not ready yet (script errors count as "not yet")
            pass
        if time.monotonic() >= end:
            return False
        time.sleep(poll_s)


def _settle(drv: Any, timeout_s: float) -> bool:
    """Wait for React to commit the last view change and for every <img> to finish loading."""
    return _wait(
        drv,
        "return new Promise(function (r) { requestAnimationFrame(function () {"
        " setTimeout(function () {"
        " var im = document.images; for (var i = 0; i < im.length; i++)"
        " if (!im[i].complete) { r(false); return; }"
        " r(true); }, 0); }); });",
        timeout_s,
    )


def _check_data_uri(uri: str) -> str | None:
    """None if ``uri`` is a well-formed, non-empty ``data:`` URI, else the reason."""
    head, sep, payload = uri.partition(",")
    if not sep:
        return "data: URI without ','"
    if head.endswith(";base64"):
        try:
            raw = base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            return "data: URI whose base64 payload does not decode"
    else:
        raw = unquote(payload).encode()
    if not raw:
        return "empty data: URI"
    return None


_JS_CALL = re.compile(r"^\s*javascript:\s*([A-Za-z_$][\w$.]*)\s*\((.*)\)\s*;?\s*$", re.S)
_JS_STR = re.compile(r"""^\s*(['"])(.*)\1\s*$""", re.S)


def _link_problem(drv: Any, link: dict[str, str]) -> str | None:
    raw = (link.get("raw") or "").strip()
    resolved = link.get("resolved") or raw
    if raw in ("", "#"):
        return None
    low = raw.lower()
    if low.startswith(("http://", "https://", "mailto:", "tel:")):
        return None
    if raw.startswith("#"):
        ident = unquote(raw[1:])
        found = drv.execute_script(
            "return !!(document.getElementById(arguments[0])"
            " || document.getElementsByName(arguments[0]).length);",
            ident,
        )
        return None if found else f"link to missing anchor {raw!r}"
    if low.startswith("javascript:"):
        m = _JS_CALL.match(raw)
        if not m:
            return (
                None
                if low.strip() in ("javascript:", "javascript:void(0)", "javascript:void(0);")
                else f"unparsed javascript link {raw[:80]!r}"
            )
        func, arg = m.group(1), m.group(2)
        defined = drv.execute_script(
            "try { return typeof (eval(arguments[0])) === 'function'; }"
            " catch (e) { return false; }",
            func,
        )
        if not defined:
            return f"javascript link calls undefined function {func} ({raw[:80]!r})"
        sm = _JS_STR.match(arg)
        if sm and func.endswith("showResultInfo"):
            ok = drv.execute_script(
                "return typeof results !== 'undefined' && arguments[0] in results;", sm.group(2)
            )
            return (
                None
                if ok
                else f"javascript link to a result the report does not have: {sm.group(2)!r}"
            )
        if sm and func.endswith("showCategory"):
            ok = drv.execute_script(
                "return typeof categories !== 'undefined' && arguments[0] in categories;",
                sm.group(2),
            )
            return (
                None
                if ok
                else f"javascript link to a category the report does not have: {sm.group(2)!r}"
            )
        return None
    if low.startswith("data:"):
        why = _check_data_uri(raw)
        return None if why is None else f"{why} (link {link.get('text') or raw[:40]!r})"
    url = urlparse(resolved)
    if url.scheme == "file":
        path = Path(unquote(url.path))
        return None if path.exists() else f"link to missing file {str(path)!r} (href {raw!r})"
    if url.scheme in ("blob", "about"):
        return None
    return f"link with unsupported target {raw[:80]!r}"


def _docutils_message(title: str, body: str) -> str:
    """``ERROR/3: Unknown target name: "x".`` from a docutils system-message block."""
    level = re.search(r"System Message:\s*([A-Z]+/\d)", title or "")
    text = " ".join((body or "").split())
    return f"docutils {level.group(1) if level else 'message'} in a caption: {text[:200]}"


def _caption_messages(caption_html: str) -> list[str]:
    """The docutils system messages inside a rendered caption (HTML from publish_parts)."""
    out = []
    for block in re.findall(r'<div class="system-message"[^>]*>(.*?)</div>', caption_html, re.S):
        title = re.search(r'<p class="system-message-title"[^>]*>(.*?)</p>', block, re.S)
        body = block[title.end() :] if title else block
        out.append(
            _docutils_message(
                html.unescape(re.sub(r"<[^>]+>", "", title.group(1))) if title else "",
                html.unescape(re.sub(r"<[^>]+>", " ", body)),
            )
        )
    return out


def _image_label(im: dict[str, Any]) -> str:
    src = im.get("src") or ""
    m = re.search(r"filename=([^;,]+)", src) if src.startswith("data:") else None
    return im.get("alt") or (m.group(1) if m else (src[:80] + ("…" if len(src) > 80 else "")))


def _collect(
    drv: Any, where: str, problems: list[str], seen: set[str], broken_srcs: set[str]
) -> None:
    state = drv.execute_script(_SCAN)
    for im in state["images"]:
        label = _image_label(im)
        if not im["complete"]:
            problems.append(f"{where}: image {label!r} did not finish loading")
        elif im["naturalWidth"] == 0:
            problems.append(f"{where}: broken image {label!r} (naturalWidth 0)")
            broken_srcs.add(im["src"])
    for ln in state["links"]:
        key = ln.get("raw") or ""
        if key in seen:
            continue
        seen.add(key)
        why = _link_problem(drv, ln)
        if why:
            problems.append(f"{where}: {why}")
    for msg in state["messages"]:
        problems.append(f"{where}: {_docutils_message(msg['title'], msg['body'])}")


def _js_errors(drv: Any, broken_srcs: set[str]) -> list[str]:
    """Errors recorded by the injected hook, then SEVERE browser-log entries not already known.

    A browser-log entry is dropped when it repeats a hook error (same "Uncaught ..." text) or
    is the failed load of an image already reported as broken.
    """
    out: list[str] = []
    try:
        out.extend(drv.execute_script("return (window.__reportErrors || []).splice(0);") or [])
    except Exception as exc:  # the page is gone
        out.append(f"cannot read the page's error log: {exc.__class__.__name__}")
    try:
        entries = drv.get_log("browser")
    except Exception:  # a driver without log support: the injected hook still reports
        entries = []
    for entry in entries:
        if entry.get("level") != "SEVERE":
            continue
        msg = str(entry.get("message", ""))
        if any(src and src in msg for src in broken_srcs):
            continue
        m = re.search(r"(Uncaught .*)$", msg)
        if m and any(m.group(1)[:120] in known for known in out):
            continue
        out.append(f"browser log: {msg[:300]}")
    return out


def check_report(
    html_path: str | os.PathLike[str], *, timeout_s: float = 60.0, snakemake_report: bool = True
) -> list[str]:
    """Open ``html_path`` in headless Chromium, walk every result, and list what is broken.

    Parameters
    ----------
    html_path
        The HTML file (``snakemake --report report.html``).
    timeout_s
        Budget for loading the page and for each view change (s).
    snakemake_report
        Walk the Snakemake report app (categories, results, captions, contents). False checks
        only the page as loaded (any HTML page).

    Returns
    -------
    list of str
        One line per problem: the page failed to load, JS errors, broken images, links to
        missing targets, RST error messages in captions. Empty when everything is fine.
    """
    path = Path(html_path).resolve()
    if not path.is_file():
        return [f"{path}: no such file"]
    problems: list[str] = []
    seen_links: set[str] = set()
    broken: set[str] = set()
    profile = tempfile.mkdtemp(prefix="report-check-chromium-")
    drv = None
    try:
        try:
            drv = _driver(profile, timeout_s)
        except Exception as exc:
            return [
                f"cannot start headless Chromium: {exc.__class__.__name__}: "
                f"{str(exc).splitlines()[0] if str(exc) else ''}"
            ]
        drv.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": _ERROR_HOOK})
        try:
            drv.get(path.as_uri())
        except Exception as exc:
            return [
                f"{path.name}: page failed to load: {exc.__class__.__name__}: "
                f"{str(exc).splitlines()[0] if str(exc) else ''}"
            ]
        if not _wait(drv, "return document.readyState === 'complete';", timeout_s):
            problems.append(f"{path.name}: page failed to load within {timeout_s:g} s")
        if not snakemake_report:
            _settle(drv, timeout_s)
            _collect(drv, "page", problems, seen_links, broken)
            problems.extend(f"page: {e}" for e in _js_errors(drv, broken))
            return problems

        ready = _wait(
            drv,
            "return typeof results !== 'undefined' && typeof categories !== 'undefined'"
            " && typeof app !== 'undefined' && !!app &&"
            " document.querySelector('#app')"
            " && document.querySelector('#app').children.length > 0;",
            timeout_s,
        )
        if not ready:
            problems.append(
                f"{path.name}: page failed to load: the Snakemake report app did not render "
                f"within {timeout_s:g} s (no results/categories/app)"
            )
            problems.extend(f"load: {e}" for e in _js_errors(drv, broken))
            return problems
        _settle(drv, timeout_s)
        _collect(drv, "start page", problems, seen_links, broken)
        problems.extend(f"start page: {e}" for e in _js_errors(drv, broken))

        cats = drv.execute_script("return categories;") or {}
        results = (
            drv.execute_script(
                "var o = {}; for (var k in results) o[k] = {mime: results[k].mime_type || '',"
                " name: results[k].name || k,"
                " caption: results[k].caption || '', has_uri: !!results[k].data_uri}; return o;"
            )
            or {}
        )
        listed: set[str] = set()
        for cat in sorted(cats):
            subcats = cats[cat] or {}
            drv.execute_script("app.showCategory(arguments[0]);", cat)
            _settle(drv, timeout_s)
            _collect(drv, f"category {cat!r}", problems, seen_links, broken)
            problems.extend(f"category {cat!r}: {e}" for e in _js_errors(drv, broken))
            for sub in sorted(subcats):
                where = f"{cat} / {sub}"
                drv.execute_script(
                    "app.setView({navbarMode: 'subcategory', category: arguments[0],"
                    " subcategory: arguments[1]});",
                    cat,
                    sub,
                )
                _settle(drv, timeout_s)
                _collect(drv, where, problems, seen_links, broken)
                problems.extend(f"{where}: {e}" for e in _js_errors(drv, broken))
                for res in subcats[sub] or []:
                    listed.add(res)
                    info = results.get(res)
                    rwhere = f"{where} / {res}"
                    if info is None:
                        problems.append(f"{rwhere}: listed in categories but missing from results")
                        continue
                    if not info["has_uri"]:
                        problems.append(f"{rwhere}: result has no embedded content (data_uri)")
                    drv.execute_script("app.showResultInfo(arguments[0]);", res)
                    _settle(drv, timeout_s)
                    for m in _caption_messages(info["caption"]):
                        problems.append(f"{rwhere}: {m}")
                    mime = info["mime"]
                    content = (
                        "img"
                        if mime.startswith("image/")
                        else "html"
                        if mime == "text/html"
                        else "pdf"
                        if mime == "application/pdf"
                        else None
                    )
                    if content is not None:
                        drv.execute_script(
                            "app.setView({content: arguments[0],"
                            " contentPath: results[arguments[1]].data_uri,"
                            " resultPath: arguments[1]});",
                            content,
                            res,
                        )
                        if not _settle(drv, timeout_s):
                            problems.append(
                                f"{rwhere}: content did not finish loading within {timeout_s:g} s"
                            )
                        if content == "img":  # a broken one is reported by the image scan below
                            shown = drv.execute_script(
                                "var im = document.querySelectorAll('img');"
                                " for (var i = 0; i < im.length; i++)"
                                " if (im[i].src === results[arguments[0]].data_uri) return true;"
                                " return false;",
                                res,
                            )
                            if not shown:
                                problems.append(f"{rwhere}: image result is not displayed")
                    _collect(drv, rwhere, problems, seen_links, broken)
                    problems.extend(f"{rwhere}: {e}" for e in _js_errors(drv, broken))
        for res in sorted(set(results) - listed):
            problems.append(f"result {res!r} is in no category (not reachable in the report)")
        # duplicates (the same broken image seen from several views) are reported once
        return list(dict.fromkeys(problems))
    finally:
        if drv is not None:
            with contextlib.suppress(Exception):
                drv.quit()
        shutil.rmtree(profile, ignore_errors=True)


if __name__ == "__main__":  # python tests/report_check.py report.html
    import sys

    found = check_report(sys.argv[1])
    print(json.dumps(found, indent=1, ensure_ascii=False) if found else "report OK")
    sys.exit(1 if found else 0)
