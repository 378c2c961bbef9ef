"""The repository's markdown, rewritten for the book: links resolved to the book's pages (a
source file's link to its page with line anchors, an image to its copy), headings given the
anchors GitHub gives them, equations marked for KaTeX (mathtext). The text is otherwise left
as the repository holds it.
"""

import posixpath
import re

import mathtext

IMAGE_SUFFIXES = {".png", ".svg", ".jpg", ".jpeg", ".gif", ".webp"}
LINK = re.compile(r"(!?)\[((?:[^\[\]]|\[[^\]]*\])*)\]\(([^()\s]*(?:\([^()\s]*\)[^()\s]*)*)(\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})(.*)$")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def slug(text):
    """GitHub's heading anchor, which the repository's links use (and tests/docs.rs checks)."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # a link keeps its text
    text = re.sub(r"<[^>]+>", "", text).strip().lower()
    return "".join(c for c in text.replace(" ", "-") if c.isalnum() or c in "-_")


def plain(text):
    """A heading as sidebar text: no code marks, links or emphasis."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    return text.replace("`", "").replace("**", "").replace("*", "")


def code_spans(text):
    """(start, end) of each code span of a paragraph."""
    return [(m.start(), m.end()) for m in re.finditer(r"(`+)(?!`).*?(?<!`)\1(?!`)", text, re.S)]


def md_code(text, language):
    """A fenced code block holding `text` exactly, whatever backticks it contains."""
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return f"{fence}{language}\n{text.rstrip(chr(10))}\n{fence}\n"


def split(text, level):
    """(heading line or None, body lines) sections of `text` at headings of `level` #s."""
    sections, current, fence = [], [None, []], None
    for line in text.split("\n"):
        match = FENCE.match(line)
        if match and not fence:
            fence = match.group(2)
        elif fence and line.strip().startswith(fence):
            fence = None
        elif not fence and re.match(rf"^#{{{level}}}\s", line):
            sections.append(current)
            current = [line, []]
            continue
        current[1].append(line)
    sections.append(current)
    return sections

def headings(text):
    """The GitHub anchors of every heading of a file, in order, duplicates numbered."""
    seen, anchors, fence = {}, [], None
    for line in text.split("\n"):
        match = FENCE.match(line)
        if match and not fence:
            fence = match.group(2)
            continue
        if fence:
            if line.strip().startswith(fence):
                fence = None
            continue
        heading = HEADING.match(line)
        if heading:
            base = slug(heading.group(2))
            count = seen.get(base, 0)
            seen[base] = count + 1
            anchors.append(base if count == 0 else f"{base}-{count}")
    return anchors


def title_of(text, fallback):
    for line in text.split("\n"):
        heading = HEADING.match(line)
        if heading:
            return plain(re.sub(r"\s*\{#[^}]*\}$", "", heading.group(2)))
    return fallback


class Rewriter:
    """Where each repository file is in the book, and the rewriting of markdown for it."""

    def __init__(self, repo):
        self.repo = repo
        self.src = {}  # repo markdown path -> default page path
        self.anchors = {}  # (repo markdown path, anchor) -> page path
        self.sources = {}  # repo file path -> source page path (filled while links resolve)
        self.images = set()  # repo paths of images the pages show
        self.dirs = {}  # repo directory -> page path
        self.warnings = []

    def resolve(self, url, source, page):
        """The book's link for a repository link `url` written in `source`, shown on `page`."""
        if re.match(r"^[a-z][a-z0-9+.-]*:", url) or url.startswith("//"):
            return url
        path, _, anchor = url.partition("#")
        if path:
            target = posixpath.normpath(posixpath.join(posixpath.dirname(source), path))
        else:
            target = source
        if target.startswith("../") or target == "..":
            self.warnings.append(f"{source}: link {url} leaves the repository")
            return url
        full = self.repo / target
        if full.is_dir():
            if (full / "README.md").exists():
                target = posixpath.join(target, "README.md").lstrip("./") if target != "." else "README.md"
            else:
                book_path = self.dirs.setdefault(target, f"source/{target}/index.md")
                return self.relative(book_path, page) + (f"#{anchor}" if anchor else "")
        elif not full.exists():
            self.warnings.append(f"{source}: link {url}: {target} does not exist")
            return url
        suffix = posixpath.splitext(target)[1].lower()
        if suffix in IMAGE_SUFFIXES:
            self.images.add(target)
            return self.relative(target, page)
        if suffix == ".md":
            if target not in self.src:
                # mdBook renders a chapter named README.md as index.html: name it so.
                folder, name = posixpath.split(target)
                name = "index.md" if name.lower() == "readme.md" else name
                self.src[target] = posixpath.join("other", folder, name)
            book_path = self.anchors.get((target, anchor), self.src[target]) if anchor else self.src[target]
        else:
            book_path = self.sources.setdefault(target, f"source/{target}.md")
            # GitHub's line ranges (#L10-L20) land on their first line.
            anchor = re.sub(r"^(L\d+)-L\d+$", r"\1", anchor)
        link = self.relative(book_path, page)
        return link + (f"#{anchor}" if anchor else "")

    @staticmethod
    def relative(target, page):
        return posixpath.relpath(target, posixpath.dirname(page) or ".")

    def transform(self, text, source, page, shift=0, headings_of=None):
        """Links resolved, headings given their repository anchors, equations typeset."""
        anchors = list(headings_of) if headings_of is not None else headings(text)
        out, paragraph = [], []
        lines = text.split("\n")

        def flush():
            if paragraph:
                out.append(self.inline("\n".join(paragraph), source, page))
                paragraph.clear()

        i = 0
        while i < len(lines):
            line = lines[i]
            match = FENCE.match(line)
            if match:
                flush()
                fence, block = match.group(2), []
                j = i + 1
                while j < len(lines) and not (lines[j].strip().startswith(fence)
                                              and lines[j].strip().strip(fence[0]) == ""):
                    block.append(lines[j])
                    j += 1
                out.extend(self.code_block(line, block, fence, closed=j < len(lines)))
                i = j + 1
                continue
            previous_blank = i == 0 or not lines[i - 1].strip()
            # An indented block after a blank line that holds only equations is shown typeset.
            if previous_blank and line.startswith("    ") and line.strip():
                flush()
                j = i
                while j < len(lines) and lines[j].startswith("    ") and lines[j].strip():
                    j += 1
                display = mathtext.display([l.strip() for l in lines[i:j]])
                out.extend([display] if display else lines[i:j])
                i = j
                continue
            heading = HEADING.match(line)
            if heading:
                flush()
                level = max(1, len(heading.group(1)) - shift)
                title = heading.group(2)
                # The repository's anchor, given explicitly: the title may now hold typeset math.
                anchor = anchors.pop(0) if anchors else slug(title)
                out.append(f"{'#' * level} {self.inline(title, source, page)} {{#{anchor}}}")
            elif not line.strip():
                flush()
                out.append(line)
            else:
                paragraph.append(line)
            i += 1
        flush()
        return "\n".join(out)

    def code_block(self, header, block, fence, closed=True):
        """A ```text block of equations becomes display math; any other block stays."""
        info = header.strip()[len(fence):].strip()
        if info in ("", "text"):
            display = mathtext.display([l.strip() for l in block if l.strip()])
            if display:
                return [display]
        closing = [header[: len(header) - len(header.lstrip())] + fence] if closed else []
        return [header] + block + closing

    def inline(self, text, source, page, math=True):
        """Links of a paragraph resolved and its equations marked, outside code spans."""
        out, last = [], 0
        for link in LINK.finditer(text):
            if any(start < link.start() < end for start, end in code_spans(text)):
                continue
            out.append(self.prose(text[last:link.start()], math))
            bang, label, url, title = link.groups()
            label = self.inline(label, source, page, math) if not bang else label
            out.append(f"{bang}[{label}]({self.resolve(url, source, page)}{title or ''})")
            last = link.end()
        out.append(self.prose(text[last:], math))
        return "".join(out)

    @staticmethod
    def prose(text, math):
        if not math:
            return text
        out, last = [], 0
        for start, end in code_spans(text):
            out.append(mathtext.inline(text[last:start]))
            out.append(text[start:end])
            last = end
        out.append(mathtext.inline(text[last:]))
        return "".join(out)
