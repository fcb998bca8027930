# Every label of the implementation notes that the code, tests, scripts, README or docs cite
# ("notes A3", "A3, caution 2", "notes A-8", "vectors C-1..C-7", "part B", 'notes B "Friction"')
# must exist in doc/notes/*.md: as a part heading ("## A. ..."), an item ("**A3. ...**"), a test
# vector ("**A-8**"), a numbered caution under an item's "**Cautions**", or a bold paragraph name.
# SPDX-License-Identifier: GPL-2.0-or-later
import os
import re

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NOTES = os.path.join(REPO, "doc", "notes")
SCANNED = ["pkg", "py", "scripts", "tests", "doc", "README.md"]
SUFFIXES = (".py", ".cpp", ".hpp", ".md", ".txt", ".cmake")

LABEL = r"[A-F](?:-\d+|\d+)?(?![\w'])"                 # A (part), A3 (item), A-8 (test vector)
LIST = rf"{LABEL}(?:\s*(?:,|/|and|\.\.|-)\s*{LABEL})*"  # A3, A5 and A6 / A1-A4 / C-1..C-7
# A label list after one of these words is a citation; a test vector is one anywhere.
CONTEXT = re.compile(rf"(?:\bnotes'?|algorithms\.md,?|\bpart|\bvectors?|\btests?)\s+(?:(?:test|tests|vectors?|part)\s+)?({LIST})")
VECTOR = re.compile(r"(?<![\w.-])([A-F]-\d+(?:\.\.[A-F]-\d+)?)(?![\w.])")
CAUTION = re.compile(rf"\b({LABEL}),?\s+cautions?\s+(\d+)")
NAMED = re.compile(r"\bnotes\s+([A-F])\s+\"([^\"]+)\"")


def _normalized(text):
    return text.replace("\u2011", "-")  # the notes' non-breaking hyphen


def _expand(first, last):
    """A1-A4 or C-1..C-7 -> every label of the range."""
    a, b = re.fullmatch(r"([A-F])(-?)(\d+)", first), re.fullmatch(r"([A-F])(-?)(\d+)", last)
    if not (a and b and a.group(1, 2) == b.group(1, 2)):
        return [first, last]
    return [f"{a.group(1)}{a.group(2)}{i}" for i in range(int(a.group(3)), int(b.group(3)) + 1)]


def _labels_of_list(text):
    tokens = re.findall(rf"{LABEL}|\.\.|-", text)
    labels, i = [], 0
    while i < len(tokens):
        if i + 2 < len(tokens) and tokens[i + 1] in ("..", "-") and re.fullmatch(LABEL, tokens[i + 2]):
            labels += _expand(tokens[i], tokens[i + 2])
            i += 3
        elif re.fullmatch(LABEL, tokens[i]):
            labels.append(tokens[i])
            i += 1
        else:
            i += 1
    return labels


def cited_labels(text):
    """The labels `text` cites: strings 'A', 'A3', 'A-8', 'A3 caution 2', 'B "Friction"'."""
    text = _normalized(text)
    cited = set()
    for m in CONTEXT.finditer(text):
        cited.update(_labels_of_list(m.group(1)))
    for m in VECTOR.finditer(text):
        cited.update(_labels_of_list(m.group(1)))
    for m in CAUTION.finditer(text):
        cited.add(f"{m.group(1)} caution {m.group(2)}")
    for m in NAMED.finditer(text):
        cited.add(f'{m.group(1)} "{m.group(2)}"')
    return cited


def defined_labels(text):
    """The labels the notes `text` define (the same string forms as cited_labels)."""
    text = _normalized(text)
    defined = set(re.findall(r"^## ([A-F])\. ", text, re.M))
    defined.update(re.findall(r"^\*\*([A-F]\d+)\. ", text, re.M))
    defined.update(re.findall(r"\*\*([A-F]-\d+)\b", text))
    parts = re.split(r"^(?=## [A-F]\. )", text, flags=re.M)
    for part in parts:
        head = re.match(r"## ([A-F])\. ", part)
        if head:
            defined.update(f'{head.group(1)} "{name}"' for name in re.findall(r"\*\*([^*]+?)\*\*", part))
        for item in re.split(r"^(?=\*\*[A-F]\d+\. )", part, flags=re.M):
            label = re.match(r"\*\*([A-F]\d+)\. ", item)
            cautions = item.split("**Cautions**", 1)
            if label and len(cautions) == 2:
                defined.update(f"{label.group(1)} caution {n}" for n in re.findall(r"^(\d+)\. ", cautions[1], re.M))
    return defined


def _notes_labels():
    labels = set()
    for name in sorted(os.listdir(NOTES)):
        if name.endswith(".md"):
            with open(os.path.join(NOTES, name), encoding="utf-8") as f:
                labels |= defined_labels(f.read())
    return labels


def _scanned_files():
    """Every file to scan but this one, whose made-up labels are test data."""
    for top in SCANNED:
        path = os.path.join(REPO, top)
        if os.path.isfile(path):
            yield path
        for root, dirs, files in os.walk(path):
            dirs[:] = [d for d in dirs if not d.startswith((".", "__"))]
            yield from (os.path.join(root, f) for f in files
                        if f.endswith(SUFFIXES) and os.path.join(root, f) != os.path.abspath(__file__))


def test_every_cited_label_exists_in_the_notes():
    defined = _notes_labels()
    missing, count = [], 0
    for path in _scanned_files():
        with open(path, encoding="utf-8") as f:
            cited = cited_labels(f.read())
        count += len(cited)
        missing += [f"{os.path.relpath(path, REPO)}: {label}" for label in sorted(cited - defined)]
    assert not missing, "labels cited but not in doc/notes/*.md:\n" + "\n".join(missing)
    assert count > 50, count  # the scan does find the citations


def test_the_notes_define_the_labels_the_code_relies_on():
    defined = _notes_labels()
    expected = {"A", "B", "C", "E", "A1", "A2", "A3", "A4", "A5", "A6", "A3 caution 1", "A3 caution 2", 'B "Friction"'}
    expected |= {f"A-{i}" for i in range(1, 9)} | {f"B-{i}" for i in range(1, 5)} | {f"C-{i}" for i in range(1, 8)}
    assert expected <= defined


def test_citation_forms_are_recognised():
    text = ('see notes A3, caution 2 and notes E and A5; vectors C-1..C-3; algorithms.md A1-A3, part B; '
            'the notes\' test A-8; notes B "Friction"; (notes A6, A-7)')
    assert cited_labels(text) == {"A3", "A3 caution 2", "E", "A5", "C-1", "C-2", "C-3", "A1", "A2", "B", "A-8",
                                  'B "Friction"', "A6", "A-7"}
    # no citations: variables, words, sums
    assert cited_labels("A0 = area; E0 = energy; x = A-b; the notes: CGAL's bound; part of E") == set()


def test_a_made_up_label_is_reported_missing():
    made_up = 'notes A9, caution 3 and vectors C-1..C-9; part F; notes C "Nonexistent"'
    assert cited_labels(made_up) - _notes_labels() == {"A9", "A9 caution 3", "C-8", "C-9", 'C "Nonexistent"'}
