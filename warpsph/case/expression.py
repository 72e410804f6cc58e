"""Arithmetic expressions of the coordinates, for case files (initial and exact velocity fields).

A whitelist over Python's ``ast``: numbers, the variables a caller allows (``x``, ``y``, and ``t`` for an exact
solution), the constants ``pi`` and ``e``, ``+ - * / **``, comparisons (``<  <= > >=``, for ``where``) and the
functions in FUNCTIONS, each applied elementwise with numpy. Anything else (attributes, subscripts, other names,
keyword arguments) is refused when the case is read, so a case file cannot run code.
"""

from __future__ import annotations

import ast
import math
import operator
from typing import Callable

import numpy as np

FUNCTIONS: dict[str, tuple[Callable, int]] = {  # name -> (numpy function, number of arguments)
    "sin": (np.sin, 1), "cos": (np.cos, 1), "tan": (np.tan, 1),
    "sinh": (np.sinh, 1), "cosh": (np.cosh, 1), "tanh": (np.tanh, 1),
    "exp": (np.exp, 1), "log": (np.log, 1), "sqrt": (np.sqrt, 1), "abs": (np.abs, 1),
    "atan2": (np.arctan2, 2), "hypot": (np.hypot, 2), "min": (np.minimum, 2), "max": (np.maximum, 2),
    "where": (np.where, 3),
}
CONSTANTS = {"pi": math.pi, "e": math.e}
_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.Pow: operator.pow}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}
_COMPARE = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge}
MAX_LENGTH = 2000  # characters of one expression
MAX_DEPTH = 60  # nesting of operators and calls (Python's parser and this evaluator recurse once per level)


class Expression:
    """``Expression("-cos(2*pi*x)*sin(2*pi*y)", ("x", "y"))(x=xs, y=ys)`` -> an array of the broadcast shape.

    Raises ValueError (a one-line reason) for text that is not such an expression.
    """

    def __init__(self, text: str, variables: tuple[str, ...]):
        if not isinstance(text, str):
            raise ValueError(f"expected a number or an expression string, got {text!r}")
        if len(text) > MAX_LENGTH:
            raise ValueError(f"an expression is limited to {MAX_LENGTH} characters, got {len(text)}")
        self.text = text
        self.variables = tuple(variables)
        try:
            tree = ast.parse(text.strip(), mode="eval")
        except SyntaxError as err:
            raise ValueError(f"cannot parse {text!r} ({err.msg})") from None
        except (RecursionError, MemoryError):
            raise ValueError(f"nested too deeply (at most {MAX_DEPTH} levels)") from None
        self._check(tree.body, 0)
        self._tree = tree.body

    def _check(self, node: ast.AST, depth: int) -> None:
        if depth > MAX_DEPTH:
            raise ValueError(f"nested too deeply (at most {MAX_DEPTH} levels)")
        depth += 1
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise ValueError(f"{node.value!r} is not a number")
            if not abs(node.value) < 1.7e308:  # an integer past double precision, or inf
                raise ValueError(f"{str(node.value)[:20]}... is out of the range of double precision")
        elif isinstance(node, ast.Name):
            if node.id not in self.variables and node.id not in CONSTANTS:
                allowed = ", ".join(self.variables + tuple(CONSTANTS))
                raise ValueError(f"unknown name {node.id!r}; use {allowed} and the functions {', '.join(FUNCTIONS)}")
        elif isinstance(node, ast.BinOp):
            if type(node.op) not in _BINARY:
                raise ValueError("only + - * / ** are allowed as operators")
            self._check(node.left, depth)
            self._check(node.right, depth)
        elif isinstance(node, ast.UnaryOp):
            if type(node.op) not in _UNARY:
                raise ValueError("only unary + and - are allowed")
            self._check(node.operand, depth)
        elif isinstance(node, ast.Compare):
            if len(node.ops) != 1 or type(node.ops[0]) not in _COMPARE:
                raise ValueError("a comparison is one of a < b, a <= b, a > b, a >= b")
            self._check(node.left, depth)
            self._check(node.comparators[0], depth)
        elif isinstance(node, ast.Call):
            name = node.func.id if isinstance(node.func, ast.Name) else None
            if name not in FUNCTIONS:
                raise ValueError(f"unknown function {ast.unparse(node.func)!r}; use {', '.join(FUNCTIONS)}")
            nargs = FUNCTIONS[name][1]
            if node.keywords or len(node.args) != nargs:
                raise ValueError(f"{name} takes {nargs} argument{'s' if nargs > 1 else ''}")
            for a in node.args:
                self._check(a, depth)
        else:
            raise ValueError(f"{ast.unparse(node)!r} is not allowed in an expression")

    def __call__(self, **values) -> np.ndarray:
        missing = [v for v in self.variables if v not in values]
        if missing:
            raise TypeError(f"Expression needs {', '.join(missing)}")  # a programming error, not user input
        env = {k: np.asarray(v, float) for k, v in values.items()}
        shape = np.broadcast_shapes(*(a.shape for a in env.values())) if env else ()
        with np.errstate(all="ignore"):  # the caller checks the result is finite and names the key
            out = self._eval(self._tree, env)
        return np.broadcast_to(np.asarray(out, float), shape).copy()

    def _eval(self, node: ast.AST, env: dict):
        if isinstance(node, ast.Constant):  # numpy scalars: 1/0 and overflow give inf (checked by the caller), not errors
            return np.float64(node.value)
        if isinstance(node, ast.Name):
            return env[node.id] if node.id in env else np.float64(CONSTANTS[node.id])
        if isinstance(node, ast.BinOp):
            return _BINARY[type(node.op)](self._eval(node.left, env), self._eval(node.right, env))
        if isinstance(node, ast.UnaryOp):
            return _UNARY[type(node.op)](self._eval(node.operand, env))
        if isinstance(node, ast.Compare):  # 1.0 or 0.0, so that a comparison may enter arithmetic: -(x < 0.5)
            cmp = _COMPARE[type(node.ops[0])](self._eval(node.left, env), self._eval(node.comparators[0], env))
            return np.asarray(cmp, float)
        fn = FUNCTIONS[node.func.id][0]
        return fn(*(self._eval(a, env) for a in node.args))
