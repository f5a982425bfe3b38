"""Linear temporal logic for TRAPs: task formulas over a task's propositions, and their progression.

A formula is a nested tuple: ``('prop', name)``, ``('not', f)``, ``('and', f, g)``, ``('or', f, g)``,
``('next', f)``, ``('eventually', f)``, ``('always', f)``, ``('until', f, g)``, or the constants True and
False. ``parse`` reads the usual syntax (``! & | X F G U``, parentheses, proposition names).

Progression (Bacchus and Kabanza, 2000) rewrites a formula by what holds now into what must hold from the
next step on; it reaches True when the task's specification is met and False when it can no longer be.
``Progression`` enumerates every formula a task's can progress to, which gives the agent a finite "where
am I in the task" (a one-hot), and ``remaining`` counts the subgoals left, which the progress reward follows.
"""

from __future__ import annotations

import re
from collections import deque
from itertools import product

BINARY = {'&': 'and', '|': 'or', 'U': 'until'}
UNARY = {'!': 'not', 'X': 'next', 'F': 'eventually', 'G': 'always'}
TOKEN = re.compile(r'\s*(?:([A-Za-z_][A-Za-z0-9_]*)|(.))')


def parse(text: str):
    """A formula from text, e.g. ``F(grasped & F(lifted & F placed))``; ``U`` binds tightest of the binary
    operators, then ``&``, then ``|``."""
    tokens = [name or symbol for name, symbol in TOKEN.findall(text) if (name or symbol).strip()]
    position = 0

    def peek():
        return tokens[position] if position < len(tokens) else None

    def take(expected=None):
        nonlocal position
        token = peek()
        if token is None or (expected is not None and token != expected):
            raise ValueError(f'bad formula {text!r}: expected {expected or "more"} at token {position}')
        position += 1
        return token

    def binary(level):
        ops = ('|', '&', 'U')
        if level == len(ops):
            return unary()
        left = binary(level + 1)
        while peek() == ops[level]:
            take()
            left = (BINARY[ops[level]], left, binary(level + 1))
        return left

    def unary():
        token = peek()
        if token in UNARY:
            take()
            return (UNARY[token], unary())
        if token == '(':
            take('(')
            inner = binary(0)
            take(')')
            return inner
        name = take()
        if name in ('true', 'false'):
            return name == 'true'
        if not re.fullmatch(r'[A-Za-z_][A-Za-z0-9_]*', name):
            raise ValueError(f'bad formula {text!r}: unexpected {name!r}')
        return ('prop', name)

    formula = binary(0)
    if peek() is not None:
        raise ValueError(f'bad formula {text!r}: unexpected {peek()!r} at token {position}')
    return formula


def propositions(formula) -> set[str]:
    if isinstance(formula, bool):
        return set()
    if formula[0] == 'prop':
        return {formula[1]}
    return set().union(*(propositions(f) for f in formula[1:]))


def implies(g, f) -> bool:
    """A sound, syntactic test that ``g`` implies ``f`` (False where it cannot tell): enough to keep the
    progressions of sequential task formulas finite, e.g. F(a & F b) | F b is F b."""
    if g == f or f is True or g is False:
        return True
    if isinstance(g, tuple) and g[0] == 'and' and (implies(g[1], f) or implies(g[2], f)):
        return True
    if isinstance(g, tuple) and g[0] == 'or' and implies(g[1], f) and implies(g[2], f):
        return True
    if isinstance(f, tuple) and f[0] == 'and' and implies(g, f[1]) and implies(g, f[2]):
        return True
    if isinstance(f, tuple) and f[0] == 'or' and (implies(g, f[1]) or implies(g, f[2])):
        return True
    if isinstance(f, tuple) and f[0] == 'eventually':
        if implies(g, f[1]):
            return True
        if isinstance(g, tuple) and g[0] == 'eventually' and implies(g[1], f):
            return True
    return False


def conj(f, g):
    if f is False or g is False:
        return False
    if implies(f, g):
        return f
    if implies(g, f):
        return g
    return ('and', f, g)


def disj(f, g):
    if f is True or g is True:
        return True
    if implies(f, g):
        return g
    if implies(g, f):
        return f
    return ('or', f, g)


def progress(formula, true: set[str]):
    """What ``formula`` requires from the next step on, given the propositions ``true`` now."""
    if isinstance(formula, bool):
        return formula
    op = formula[0]
    if op == 'prop':
        return formula[1] in true
    if op == 'not':
        inner = progress(formula[1], true)
        return (not inner) if isinstance(inner, bool) else ('not', inner)
    if op == 'and':
        return conj(progress(formula[1], true), progress(formula[2], true))
    if op == 'or':
        return disj(progress(formula[1], true), progress(formula[2], true))
    if op == 'next':
        return formula[1]
    if op == 'eventually':          # F f = f | X F f
        return disj(progress(formula[1], true), formula)
    if op == 'always':              # G f = f & X G f
        return conj(progress(formula[1], true), formula)
    if op == 'until':               # f U g = g | (f & X (f U g))
        return disj(progress(formula[2], true), conj(progress(formula[1], true), formula))
    raise ValueError(f'unknown operator {op!r}')


class Progression:
    """Every formula ``formula`` progresses to, over every assignment of its propositions; ``index`` numbers
    them for the observation's one-hot."""

    def __init__(self, formula, limit: int = 64):
        self.initial = formula
        self.names = sorted(propositions(formula))
        assignments = [{n for n, v in zip(self.names, bits) if v} for bits in product((0, 1), repeat=len(self.names))]
        self.states, self.successors = [formula], {}
        queue = deque([formula])
        while queue:
            f = queue.popleft()
            # in the assignments' order, not a set's: a set of formulas iterates in the order of their strings'
            # hashes, which differ per process, so the one-hot would mean another formula in the evaluator
            nexts = [progress(f, a) for a in assignments] if not isinstance(f, bool) else [f]
            self.successors[f] = list(dict.fromkeys(nexts))
            for g in self.successors[f]:
                if g not in self.states:
                    if len(self.states) >= limit:
                        raise ValueError(f'the formula progresses to more than {limit} formulas')
                    self.states.append(g)
                    queue.append(g)
        self.index = {f: k for k, f in enumerate(self.states)}
        self.subgoals = remaining(formula)      # every progress_share divides by it: the sim asks after each primitive

    def progress_share(self, formula) -> float:
        """How far ``formula`` is along the task, in [0, 1]: the share of the initial formula's subgoals
        (``remaining``) met; 1 at True, 0 at False."""
        if formula is False:
            return 0.0
        return 1.0 - remaining(formula) / self.subgoals if self.subgoals else 1.0


def remaining(formula) -> float:
    """Subgoals still to meet: one per proposition and per temporal operator on the way to it; a conjunction
    needs both sides', a disjunction the nearer side's, an always-formula what it keeps asking (inf: False)."""
    if formula is True:
        return 0.0
    if formula is False:
        return float('inf')
    op = formula[0]
    if op in ('prop', 'not'):
        return 1.0
    if op == 'and':
        return remaining(formula[1]) + remaining(formula[2])
    if op == 'or':
        return min(remaining(formula[1]), remaining(formula[2]))
    if op == 'until':
        return remaining(formula[2])
    if op == 'always':
        return remaining(formula[1])
    return 1.0 + remaining(formula[1])          # next, eventually
