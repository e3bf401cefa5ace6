"""The digest of the code that decides a cached result.

A cache key hashes the source of the modules that compute a result. It hashes their
syntax tree without docstrings (comments are not in the tree), so that editing a
docstring or a comment keeps every finished simulation and solve, while any change to
the code itself, a constant included, gives new keys. Files other than Python source
(set-up tables) are hashed by their bytes.
"""
from __future__ import annotations

import ast
import hashlib
from pathlib import Path

_DOCUMENTED = (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)


def _without_docstring(body: list) -> list:
    first = body[0] if body else None
    if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
            and isinstance(first.value.value, str)):
        return body[1:] or [ast.Pass()]
    return body


def code_text(path) -> bytes:
    """What of ``path`` decides a result: a ``.py`` file's syntax tree without its
    docstrings, dumped; any other file's bytes."""
    path = Path(path)
    data = path.read_bytes()
    if path.suffix != ".py":
        return data
    tree = ast.parse(data, filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, _DOCUMENTED):
            node.body = _without_docstring(node.body)
    return ast.dump(tree, annotate_fields=False).encode()


def source_digest(paths) -> str:
    """Hex sha256 of the files' names and :func:`code_text`, in the order given."""
    h = hashlib.sha256()
    for path in paths:
        h.update(Path(path).name.encode())
        h.update(code_text(path))
    return h.hexdigest()
