#!/usr/bin/env python3
"""Loads every page of the built book in headless Chromium and checks what a reader gets.

    book/check.py [--repo DIR] [--book DIR] [--out DIR]

For every page (served over HTTP from target/book/, as GitHub Pages serves it): no script
error in the console; nothing loaded from outside the book (scripts, styles, fonts: it works
offline); every internal link leads to a file of the book and every #anchor to an element of
its page; every image decodes (naturalWidth > 0); every equation is typeset (each .math
element holds KaTeX's output, none is a KaTeX error). Against the repository, found here and
not from the generator: every stage examples/0N-*.rs has a page that shows its whole program,
byte for byte, with a copy button, and a coloured diff whose added lines are the stage's and
whose removed lines are the stage before's; every exercise has a page with its title, one
folded hint per `## ` of its hints.md (shown one at a time) and a link to its solution.
Search for "swapchain" must list stage pages and land on one. Screenshots of the front page,
a stage page and an exercise page go to target/book-check/. Last, a self-test: a copy of one
stage page with a broken link, a broken anchor, a missing image, a script error, an equation
KaTeX cannot read, a script from a CDN and no diff must fail each of those checks, or the
check itself is broken.
"""

import argparse
import functools
import http.server
import re
import shutil
import sys
import threading
import time
import urllib.parse
from pathlib import Path

from selenium import webdriver
from selenium.common.exceptions import TimeoutException
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

ROOT = Path(__file__).resolve().parent.parent

# Everything a page check needs from the loaded page, in one round trip.
PAGE_FACTS = """
const math = Array.from(document.querySelectorAll('.math'));
const program = document.querySelector('.stage-program[data-stage]');
const diff = document.querySelector('.stage-diff');
const visible = (e) => e !== null && e.getBoundingClientRect().height > 0;
return {
  links: Array.from(document.querySelectorAll('a[href]')).map((a) => a.href),
  ids: Array.from(document.querySelectorAll('[id]')).map((e) => e.id)
        .concat(Array.from(document.querySelectorAll('a[name]')).map((a) => a.name)),
  resources: performance.getEntriesByType('resource').map((e) => e.name),
  images: Array.from(document.images).map((i) => [i.currentSrc || i.src, i.complete && i.naturalWidth > 0]),
  math: math.length,
  typeset: math.filter((e) => e.querySelector('.katex') !== null).length,
  katexErrors: document.querySelectorAll('.katex-error').length,
  stage: program ? program.dataset.stage : null,
  program: program && program.querySelector('pre code') ? program.querySelector('pre code').textContent : null,
  programVisible: program ? visible(program.querySelector('pre')) : false,
  copyButton: program ? program.querySelector('button.clip-button') !== null : false,
  diffBefore: diff ? diff.dataset.before : null,
  diffVisible: visible(diff),
  added: diff ? Array.from(diff.querySelectorAll('.add')).map((e) => e.textContent) : [],
  removed: diff ? Array.from(diff.querySelectorAll('.del')).map((e) => e.textContent) : [],
  addColour: diff && diff.querySelector('.add') ? getComputedStyle(diff.querySelector('.add')).backgroundColor : null,
  h1: Array.from(document.querySelectorAll('main h1')).map((h) => h.textContent.trim()),
  hints: document.querySelectorAll('details.hint').length,
  solutionLinks: Array.from(document.querySelectorAll('main a[href]')).filter((a) => a.href.includes('/solutions/')).length,
};
"""


class Server:
    """The book over HTTP on a free local port, for as long as the check runs."""

    def __init__(self, folder):
        handler = functools.partial(Quiet, directory=str(folder))
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self.base = f"http://127.0.0.1:{self.httpd.server_address[1]}/"
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def close(self):
        self.httpd.shutdown()


class Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def browser():
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium") or "/usr/bin/chromium"
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1280,1000", "--hide-scrollbars"):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver") or "/usr/bin/chromedriver"),
                              options=options)
    driver.set_page_load_timeout(60)
    return driver


def load(driver, url):
    driver.get(url)
    WebDriverWait(driver, 30).until(lambda d: d.execute_script("return document.readyState") == "complete")


def page_url(base, page):
    return base + urllib.parse.quote(page)


class Check:
    def __init__(self, repo, book, driver, base):
        self.repo, self.book, self.driver, self.base = repo, book, driver, base
        self.problems = []
        self.facts = {}  # page -> facts

    def fail(self, page, message):
        self.problems.append(f"{page}: {message}")

    # --- every page ------------------------------------------------------------------------

    def visit(self, page):
        load(self.driver, page_url(self.base, page))
        facts = self.driver.execute_script(PAGE_FACTS)
        for entry in self.driver.get_log("browser"):
            # toc.html is the sidebar's frame for readers without scripts: loaded on its own,
            # the browser asks the server root for a favicon, which is not the book's.
            if page == "toc.html" and "/favicon.ico - " in entry["message"]:
                continue
            if entry["level"] == "SEVERE":
                self.fail(page, f"console error: {entry['message']}")
        for resource in facts["resources"]:
            if not resource.startswith(self.base) and not resource.startswith("data:"):
                self.fail(page, f"loads {resource} from outside the book (it must work offline)")
        for src, ok in facts["images"]:
            if not ok:
                self.fail(page, f"image does not decode: {src}")
        if facts["typeset"] != facts["math"]:
            self.fail(page, f"{facts['math'] - facts['typeset']} of {facts['math']} equations not typeset")
        if facts["katexErrors"]:
            self.fail(page, f"{facts['katexErrors']} KaTeX errors")
        self.facts[page] = facts
        return facts

    def links(self):
        """Every internal link and anchor of every visited page, once all ids are known."""
        ids = {page: set(facts["ids"]) for page, facts in self.facts.items()}
        for page, facts in self.facts.items():
            for href in facts["links"]:
                url = urllib.parse.urlsplit(href)
                if not href.startswith(self.base):
                    continue
                path = urllib.parse.unquote(url.path).lstrip("/") or "index.html"
                if path.endswith("/"):
                    path += "index.html"
                if not (self.book / path).is_file():
                    self.fail(page, f"link to a missing file: {href}")
                    continue
                anchor = urllib.parse.unquote(url.fragment)
                if anchor and path.endswith(".html"):
                    if path not in ids:
                        self.facts_of_unvisited(path, ids)
                    if anchor not in ids.get(path, set()):
                        self.fail(page, f"link to a missing anchor: {href}")

    def facts_of_unvisited(self, path, ids):
        load(self.driver, page_url(self.base, path))
        ids[path] = set(self.driver.execute_script(PAGE_FACTS)["ids"])

    # --- against the repository ------------------------------------------------------------

    def stages(self):
        stages = sorted(f"examples/{p.name}" for p in (self.repo / "examples").glob("0*.rs")
                        if re.match(r"^0\d-", p.name))
        shown = {facts["stage"]: page for page, facts in self.facts.items()
                 if facts["stage"] and page != "print.html"}
        for at, stage in enumerate(stages):
            page = shown.get(stage)
            if page is None:
                self.fail("book", f"no page shows the program of {stage}")
                continue
            facts = self.facts[page]
            program = (self.repo / stage).read_text(encoding="utf-8")
            if facts["program"] is None or facts["program"].rstrip("\n") != program.rstrip("\n"):
                self.fail(page, f"the program shown is not {stage} as the repository holds it")
            if not facts["programVisible"]:
                self.fail(page, f"the program of {stage} is not visible")
            if not facts["copyButton"]:
                self.fail(page, f"the program of {stage} has no copy button")
            if at == 0:
                continue
            before = stages[at - 1]
            if facts["diffBefore"] != before or not facts["diffVisible"]:
                self.fail(page, f"no visible diff of {stage} from {before}")
                continue
            old = set((self.repo / before).read_text(encoding="utf-8").splitlines())
            new = set(program.splitlines())
            added = [line[1:] for line in facts["added"]]
            removed = [line[1:] for line in facts["removed"]]
            if not added and not removed:
                self.fail(page, "the diff adds and removes nothing")
            if any(line not in new for line in added) or any(line not in old for line in removed):
                self.fail(page, f"the diff's lines are not those of {before} and {stage}")
            if facts["addColour"] in (None, "rgba(0, 0, 0, 0)"):
                self.fail(page, "the diff's added lines are not coloured")
        self.stage_pages = [shown[s] for s in stages if s in shown]

    def exercises(self):
        for folder in sorted((self.repo / "exercises").iterdir()):
            if not (re.match(r"^\d+-", folder.name) and (folder / "README.md").exists()):
                continue
            page = f"exercises/{folder.name}.html"
            facts = self.facts.get(page)
            if facts is None:
                self.fail("book", f"no page for {folder.name}")
                continue
            title = (folder / "README.md").read_text(encoding="utf-8").split("\n", 1)[0].lstrip("# ").strip()
            title = title.replace("`", "").replace("*", "")
            if title not in facts["h1"]:
                self.fail(page, f"its title is not {title!r} ({facts['h1']})")
            hints = folder / "hints.md"
            expected = len(re.findall(r"^## ", hints.read_text(encoding="utf-8"), re.M)) if hints.exists() else 0
            if facts["hints"] != expected:
                self.fail(page, f"{facts['hints']} folded hints, hints.md has {expected}")
            if (self.repo / "exercises/solutions" / folder.name).is_dir() and not facts["solutionLinks"]:
                self.fail(page, "no link to its solution")

    def hints_one_at_a_time(self, page):
        load(self.driver, page_url(self.base, page))
        hints = self.driver.find_elements(By.CSS_SELECTOR, "details.hint")
        if len(hints) < 2:
            self.fail(page, "fewer than two hints to fold")
            return
        if not hints[0].is_displayed() or hints[1].is_displayed():
            self.fail(page, "before any hint is open, not exactly the first is shown")
        hints[0].find_element(By.TAG_NAME, "summary").click()
        if not hints[1].is_displayed() or (len(hints) > 2 and hints[2].is_displayed()):
            self.fail(page, "with the first hint open, the second is not the only next one shown")

    def search(self, word):
        load(self.driver, self.base + "index.html")
        self.driver.find_element(By.ID, "mdbook-search-toggle").click()
        bar = self.driver.find_element(By.ID, "mdbook-searchbar")
        bar.send_keys(word)
        try:
            WebDriverWait(self.driver, 20).until(
                lambda d: d.find_elements(By.CSS_SELECTOR, "#mdbook-searchresults li a"))
        except TimeoutException:
            self.fail("search", f"no results for {word!r}")
            return
        results = [a.get_attribute("href") for a in
                   self.driver.find_elements(By.CSS_SELECTOR, "#mdbook-searchresults li a")]
        on_stages = [r for r in results if any(urllib.parse.urlsplit(r).path.lstrip("/") == urllib.parse.quote(p)
                                               for p in self.stage_pages)]
        print(f"book-check: search {word!r}: {len(results)} results, {len(on_stages)} on stage pages")
        if not on_stages:
            self.fail("search", f"{word!r} lists no stage page: {results[:5]}")
            return
        link = next(a for a in self.driver.find_elements(By.CSS_SELECTOR, "#mdbook-searchresults li a")
                    if a.get_attribute("href") == on_stages[0])
        link.click()
        WebDriverWait(self.driver, 20).until(lambda d: d.current_url.split("#")[0].split("?")[0]
                                             == on_stages[0].split("#")[0].split("?")[0])
        load(self.driver, self.driver.current_url)
        landed = self.driver.execute_script(
            "return [document.querySelectorAll('.stage-program').length,"
            " Array.from(document.querySelectorAll('main mark')).map((m) => m.textContent.toLowerCase())]")
        if not landed[0] or word not in landed[1]:
            self.fail("search", f"the result {on_stages[0]} does not land on a stage with {word!r} marked")

    def screenshot(self, page, name, out, scroll=None, click=None):
        load(self.driver, page_url(self.base, page))
        if click:
            self.driver.find_element(By.CSS_SELECTOR, click).click()
        if scroll:
            self.driver.execute_script(f"document.querySelector({scroll!r}).scrollIntoView();"
                                       " window.scrollBy(0, -60);")
        time.sleep(0.3)
        self.driver.save_screenshot(str(out / name))


def self_test(repo, book, out, driver):
    """A broken copy of one stage page must fail each check it breaks: the names of the checks
    that let it pass (none, when the check works)."""
    scratch = out / "broken-book"
    if scratch.exists():
        shutil.rmtree(scratch)
    shutil.copytree(book, scratch)
    page = next(p.relative_to(scratch).as_posix() for p in sorted((scratch / "tour").glob("*.html"))
                if "stage-diff" in p.read_text(encoding="utf-8"))
    text = (scratch / page).read_text(encoding="utf-8")
    text = re.sub(r'<pre class="stage-diff".*?</pre>', "", text, count=1, flags=re.S)
    text = text.replace("</main>", '<a href="no-such-page.html">x</a><a href="#no-such-anchor">y</a>'
                                   '<img src="no-such-image.png"><script>noSuchFunction();</script>'
                                   '<span class="math" data-tex="\\frac{">x</span>'
                                   '<script src="http://cdn.invalid/x.js"></script></main>', 1)
    (scratch / page).write_text(text, encoding="utf-8")
    server = Server(scratch)
    try:
        check = Check(repo, scratch, driver, server.base)
        check.visit(page)
        check.links()
        check.stages()
    finally:
        server.close()
        shutil.rmtree(scratch)
    expected = {"a missing file": "link to a missing file", "a missing anchor": "link to a missing anchor",
                "an image that does not decode": "image does not decode", "a script error": "console error",
                "no diff": "no visible diff", "an equation KaTeX cannot read": "equations not typeset",
                "a script from a CDN": "from outside the book"}
    missed = [what for what, text in expected.items() if not any(text in p for p in check.problems)]
    print(f"book-check: self-test on a broken copy of {page} (each of these must be found):")
    for problem in check.problems:
        print(f"book-check:   found {problem[:160]}")
    return missed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repo", type=Path, default=ROOT)
    parser.add_argument("--book", type=Path, help="the built book (default REPO/target/book)")
    parser.add_argument("--out", type=Path, help="screenshots (default REPO/target/book-check)")
    parser.add_argument("--no-self-test", action="store_true")
    args = parser.parse_args()
    repo = args.repo.resolve()
    book = (args.book or repo / "target/book").resolve()
    out = (args.out or repo / "target/book-check").resolve()
    out.mkdir(parents=True, exist_ok=True)
    if not (book / "index.html").exists():
        sys.exit(f"book-check: no {book}/index.html: run `make book` first")

    started = time.monotonic()
    pages = sorted(p.relative_to(book).as_posix() for p in book.rglob("*.html"))
    server = Server(book)
    driver = browser()
    try:
        print(f"book-check: {driver.capabilities['browserName']} {driver.capabilities['browserVersion']},"
              f" {len(pages)} pages")
        check = Check(repo, book, driver, server.base)
        for page in pages:
            check.visit(page)
        check.links()
        check.stages()
        check.exercises()
        front = check.facts.get("index.html", {})
        if not front.get("typeset"):
            check.fail("index.html", "the front page has no typeset equation")
        total_math = sum(f["typeset"] for f in check.facts.values())
        total_links = sum(len(f["links"]) for f in check.facts.values())
        total_images = sum(len(f["images"]) for f in check.facts.values())
        print(f"book-check: {total_links} links, {total_images} images, {total_math} typeset equations,"
              f" {len(check.stage_pages)} stage pages")
        check.search("swapchain")
        exercise = next((p for p in pages if re.match(r"^exercises/\d+-[^/]*\.html$", p)
                         and check.facts[p]["hints"] >= 2), None)
        if exercise:
            check.hints_one_at_a_time(exercise)
        check.screenshot("index.html", "front.png", out)
        if len(check.stage_pages) > 1:
            check.screenshot(check.stage_pages[1], "stage.png", out)
            check.screenshot(check.stage_pages[1], "stage-program.png", out, scroll=".stage-program")
            check.screenshot(check.stage_pages[1], "stage-diff.png", out, scroll=".stage-diff")
        if exercise:
            check.screenshot(exercise, "exercise.png", out)
            check.screenshot(exercise, "exercise-hints.png", out, scroll="#hints", click="details.hint summary")
        missed = [] if args.no_self_test else self_test(repo, book, out, driver)
    finally:
        driver.quit()
        server.close()

    for problem in check.problems:
        print(f"book-check: {problem}", file=sys.stderr)
    if missed:
        print(f"book-check: the self-test's broken page passed these checks: {', '.join(missed)}",
              file=sys.stderr)
    if check.problems or missed:
        sys.exit(f"book-check: FAILED, {len(check.problems)} problems")
    print(f"book-check: ok, {len(pages)} pages in {time.monotonic() - started:.0f} s; screenshots in {out}")


if __name__ == "__main__":
    main()
