"""Operator mutants of Python source, generated from the AST (used by ``tools/mutation.py``).

Operators: flip ``+``/``-``, ``*``/``/``, ``**`` -> ``*``; flip ``<``/``<=``, ``>``/``>=``,
``==``/``!=``; swap the constants 0/1 and True/False; drop the right term of a sum or
difference; drop a unary minus or a ``not``; ``and``/``or``. Each mutant is one edit of the
source text (the rest of the file keeps its bytes), identified by a key that survives edits
elsewhere in the file: ``path::function::operator::original->replacement#k`` (``k`` counts
equal edits within the function).

Not mutated: docstrings and other strings, f-strings, ``raise`` and ``assert`` statements
(messages and internal checks), type annotations, ``__all__``.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from dataclasses import dataclass

BINOP_FLIPS = {ast.Add: ("+", "-"), ast.Sub: ("-", "+"), ast.Mult: ("*", "/"),
               ast.Div: ("/", "*"), ast.Pow: ("**", "*")}
CMP_FLIPS = {ast.Lt: ("<", "<="), ast.LtE: ("<=", "<"), ast.Gt: (">", ">="),
             ast.GtE: (">=", ">"), ast.Eq: ("==", "!="), ast.NotEq: ("!=", "==")}


@dataclass(frozen=True)
class Mutant:
    """One edit of one file: replace bytes ``[start, end)`` of the original by ``new``."""

    key: str
    path: str
    line: int
    start: int
    end: int
    old: str
    new: str
    operator: str

    @property
    def description(self) -> str:
        return f"line {self.line}: {self.old!r} -> {self.new!r} ({self.operator})"

    def apply(self, source: bytes) -> bytes:
        assert source[self.start:self.end].decode() == self.old, self.key
        return source[:self.start] + self.new.encode() + source[self.end:]


class _Collector(ast.NodeVisitor):
    def __init__(self, path: str, source: bytes):
        self.path, self.source = path, source
        starts = [0]
        for line in source.splitlines(keepends=True):
            starts.append(starts[-1] + len(line))
        self.line_start = starts
        self.scope: list[str] = []
        self.edits: list[tuple[str, int, int, int, str, str]] = []

    # ---- positions -------------------------------------------------------------------
    def _off(self, line: int, col: int) -> int:
        return self.line_start[line - 1] + col

    def _span(self, node: ast.AST) -> tuple[int, int]:
        return (self._off(node.lineno, node.col_offset),  # type: ignore[attr-defined]
                self._off(node.end_lineno, node.end_col_offset))  # type: ignore[attr-defined]

    def _text(self, a: int, b: int) -> str:
        return self.source[a:b].decode()

    def _add(self, op: str, line: int, a: int, b: int, new: str) -> None:
        self.edits.append((".".join(self.scope) or "<module>", line, a, b, op, new))

    def _op_between(self, left: ast.AST, right: ast.AST, symbol: str, op: str,
                    new: str) -> None:
        a, b = self._span(left)[1], self._span(right)[0]
        gap = self._text(a, b)
        pattern = (r"\b" + symbol + r"\b" if symbol.isalpha()
                   else r"(?<![*=<>!/])" + re.escape(symbol) + r"(?![*=/])")
        m = re.search(pattern, gap)
        if m is None or "#" in gap:
            return
        s = a + len(gap[:m.start()].encode())
        self._add(op, right.lineno, s, s + len(symbol.encode()), new)  # type: ignore[attr-defined]

    # ---- skipped regions ---------------------------------------------------------------
    def visit_Raise(self, node: ast.Raise) -> None:
        pass

    def visit_Assert(self, node: ast.Assert) -> None:
        pass

    def visit_JoinedStr(self, node: ast.JoinedStr) -> None:
        pass

    def visit_AnnAssign(self, node: ast.AnnAssign) -> None:
        if node.value is not None:
            self.visit(node.value)

    def visit_Assign(self, node: ast.Assign) -> None:
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            return
        self.generic_visit(node)

    def visit_arg(self, node: ast.arg) -> None:
        pass

    def _visit_scope(self, node: ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef) -> None:
        self.scope.append(node.name)
        body = node.body
        if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
            body = body[1:]  # the docstring
        for d in getattr(node, "decorator_list", []):
            self.visit(d)
        if not isinstance(node, ast.ClassDef):
            for default in [*node.args.defaults, *node.args.kw_defaults]:
                if default is not None:
                    self.visit(default)
        for stmt in body:
            self.visit(stmt)
        self.scope.pop()

    visit_FunctionDef = visit_AsyncFunctionDef = visit_ClassDef = _visit_scope

    # ---- operators ---------------------------------------------------------------------
    def visit_BinOp(self, node: ast.BinOp) -> None:
        flip = BINOP_FLIPS.get(type(node.op))
        if flip is not None:
            self._op_between(node.left, node.right, flip[0], f"{flip[0]} -> {flip[1]}", flip[1])
        if isinstance(node.op, ast.Add | ast.Sub):
            a, b = self._span(node)
            la, lb = self._span(node.left)
            if a == la:  # the left operand starts the expression: keep it, drop the rest
                self._add("drop term", node.lineno, a, b, self._text(la, lb))
        self.generic_visit(node)

    def visit_Compare(self, node: ast.Compare) -> None:
        left = node.left
        for op, right in zip(node.ops, node.comparators, strict=True):
            flip = CMP_FLIPS.get(type(op))
            if flip is not None:
                self._op_between(left, right, flip[0], f"{flip[0]} -> {flip[1]}", flip[1])
            left = right
        self.generic_visit(node)

    def visit_UnaryOp(self, node: ast.UnaryOp) -> None:
        if isinstance(node.op, ast.USub | ast.Not):
            a, b = self._span(node)
            oa, ob = self._span(node.operand)
            name = "drop unary minus" if isinstance(node.op, ast.USub) else "drop not"
            self._add(name, node.lineno, a, b, self._text(oa, ob))
        self.generic_visit(node)

    def visit_BoolOp(self, node: ast.BoolOp) -> None:
        old, new = ("and", "or") if isinstance(node.op, ast.And) else ("or", "and")
        for left, right in zip(node.values, node.values[1:], strict=False):
            self._op_between(left, right, old, f"{old} -> {new}", new)
        self.generic_visit(node)

    def visit_Constant(self, node: ast.Constant) -> None:
        v = node.value
        a, b = self._span(node)
        text = self._text(a, b)
        if isinstance(v, bool):
            self._add("swap True/False", node.lineno, a, b, str(not v))
        elif isinstance(v, int | float) and v in (0, 1) and re.fullmatch(r"[0-9._e+-]+", text):
            new = ("1" if v == 0 else "0") + (".0" if isinstance(v, float) else "")
            self._add("swap 0/1", node.lineno, a, b, new)


def parses(source: bytes) -> bool:
    """Whether ``source`` is valid Python."""
    try:
        ast.parse(source)
    except SyntaxError:
        return False
    return True


def generate(path: str, source: bytes, parse: bool = True) -> Iterator[Mutant]:
    """Every operator mutant of one file that still parses, in source order.

    ``parse=False`` skips the parse of each mutated file (the slow part: one parse of the
    whole file per mutant) and yields the unparsable mutants too, under the same ids (a
    mutant's ``#n`` counts its unparsable siblings as well)."""
    c = _Collector(path, source)
    c.visit(ast.parse(source))
    seen: dict[str, int] = {}
    for scope, line, a, b, op, new in sorted(c.edits, key=lambda e: (e[2], e[3], e[4])):
        old = source[a:b].decode()
        if old == new:
            continue
        base = f"{path}::{scope}::{op}::{' '.join(old.split())}->{' '.join(new.split())}"
        k = seen.get(base, 0)
        seen[base] = k + 1
        m = Mutant(f"{base}#{k}", path, line, a, b, old, new, op)
        if parse and not parses(m.apply(source)):
            continue
        yield m
