#!/usr/bin/python3
"""pyflakes over the Python sources given (files or directories), for scripts/test.sh's lint tier.

Two conventions of this repository that plain pyflakes misreads:
- Blender declares properties as annotations that are calls (`name: EnumProperty(items=[...])`). pyflakes takes
  every string inside an annotation for a forward reference ("undefined name 'Mode'"); here a call in an annotation
  is checked as the expression it is.
- `# noqa` on a line silences it, as flake8 does (pyflakes alone ignores the comment).
Exit code 1 when anything is reported, 2 for a path that does not exist."""
import ast
import sys
from pathlib import Path

from pyflakes import checker


class BlenderChecker(checker.Checker):
    def handleAnnotation(self, annotation, node):
        if not isinstance(annotation, ast.Call):
            return super().handleAnnotation(annotation, node)
        with self._enter_annotation(checker.AnnotationState.NONE):
            self.handleNode(annotation, node)


def check(path):
    """pyflakes' messages for one file, as 'path:line:col: message' lines."""
    source = path.read_text()
    try:
        tree = ast.parse(source, filename=str(path))
    except SyntaxError as error:
        return [f"{path}:{error.lineno}:{error.offset}: {error.msg}"]
    lines = source.splitlines()
    found = BlenderChecker(tree, filename=str(path)).messages
    return [f"{path}:{m.lineno}:{m.col + 1}: {m.message % m.message_args}"
            for m in sorted(found, key=lambda m: (m.lineno, m.col)) if "# noqa" not in lines[m.lineno - 1]]


def main(arguments):
    paths = [Path(a) for a in arguments]
    missing = [str(p) for p in paths if not p.exists()]
    if missing:
        print("lint: no such path: " + ", ".join(missing))
        return 2
    files = sorted(f for p in paths for f in (p.rglob("*.py") if p.is_dir() else [p]))
    reports = [line for f in files for line in check(f)]
    print("\n".join(reports) if reports else f"lint: pyflakes finds nothing in {len(files)} files")
    return 1 if reports else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
