#!/usr/bin/python3
"""Size limits of the sources, for scripts/test.sh's lint tier: no file over 500 lines and no function over 80.

A file or function that is longer for a reason is listed in ALLOWED with that reason. C++ functions are found by
their braces (comments and string literals stripped first): a `{` whose head, the text since the previous `;`,
`{` or `}`, has a `)` and is not a control statement opens a function unless it is already inside one; a
namespace, class, struct, enum or union opens a scope. Lambdas and blocks count toward their enclosing function.
Exit code 1 when a limit is exceeded."""
import ast
import re
import subprocess
import sys
from pathlib import Path

MAX_FILE_LINES = 500
MAX_FUNCTION_LINES = 80

# (path, function or None for the whole file) -> why it is longer.
ALLOWED = {
    ("native/python/bind_io.cpp", "bind_io"): "one m.def per exported function: the module's I/O surface in one list",
    ("native/python/bind_cut.cpp", "bind_cut"): "one m.def and its docstring per exported function",
    ("native/src/options_schema.cpp", "build_schema"): "one entry per option: the schema reads as one table",
}

CONTROL = re.compile(r"\b(if|for|while|switch|catch)\b\s*\(")
SCOPE = re.compile(r"\b(namespace|struct|class|enum|union)\b")
NAME = re.compile(r"([A-Za-z_][\w:~]*)\s*\(")


def strip_cpp(text):
    """The text with comments and literals blanked, line breaks kept so line numbers stay."""
    keep_lines = lambda m: "\n" * m.group().count("\n")  # noqa: E731
    text = re.sub(r"/\*.*?\*/", keep_lines, text, flags=re.S)
    text = re.sub(r'R"([^(\s]*)\((.*?)\)\1"', lambda m: '""' + keep_lines(m), text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'"(\\.|[^"\\\n])*"', '""', text)
    return re.sub(r"'(\\.|[^'\\\n])*'", "''", text)


def cpp_functions(text):
    """(name, first line, line count) of each function body in a C++ source."""
    text = strip_cpp(text)
    stack, found, line, head_start = [], [], 1, 0
    for i, ch in enumerate(text):
        if ch == "\n":
            line += 1
        elif ch == ";":
            head_start = i + 1
        elif ch == "{":
            head = text[head_start:i]
            inside = any(kind == "function" for kind, _, _ in stack)
            if SCOPE.search(head) and not inside:
                kind = "scope"
            elif ")" in head and not inside and not CONTROL.search(head):
                kind = "function"
            else:
                kind = "block"
            names = NAME.findall(head)
            stack.append((kind, line, names[0] if names else "?"))
            head_start = i + 1
        elif ch == "}":
            if stack:
                kind, first, name = stack.pop()
                if kind == "function":
                    found.append((name.split("::")[-1], first, line - first + 1))
            head_start = i + 1
    return found


def python_functions(text, path):
    tree = ast.parse(text, filename=str(path))
    return [(n.name, n.lineno, n.end_lineno - n.lineno + 1) for n in ast.walk(tree)
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]


def functions_of(path, text=None):
    text = path.read_text() if text is None else text
    return python_functions(text, path) if path.suffix == ".py" else cpp_functions(text)


def check(path):
    text = path.read_text()
    key = path.as_posix()
    problems = []
    lines = len(text.splitlines())
    if lines > MAX_FILE_LINES and (key, None) not in ALLOWED:
        problems.append(f"{key}: {lines} lines (limit {MAX_FILE_LINES})")
    functions = functions_of(path, text)
    for name, first, count in functions:
        if count > MAX_FUNCTION_LINES and (key, name) not in ALLOWED:
            problems.append(f"{key}:{first}: {name} is {count} lines (limit {MAX_FUNCTION_LINES})")
    return problems


def main():
    listed = subprocess.run(["git", "ls-files", "*.cpp", "*.h", "*.py"], capture_output=True, text=True, check=True)
    files = [Path(p) for p in listed.stdout.split() if Path(p).exists()]  # a deletion not yet committed
    stale = [f"{p}: {n or 'file'} is listed in ALLOWED but gone" for p, n in ALLOWED
             if not Path(p).exists() or (n and all(name != n for name, _, _ in functions_of(Path(p))))]
    problems = [p for f in files for p in check(f)] + stale
    print("\n".join(problems) if problems else
          f"structure: {len(files)} files within {MAX_FILE_LINES} lines, functions within {MAX_FUNCTION_LINES}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
