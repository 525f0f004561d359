# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Rewriting a YADE example script (its Python syntax tree, not its text) so that it runs unattended, with another
time step and contact law, and ends in the probe (yade_nsd.study.example_probe):

* the GUI goes: `from yade import qt` binds qt to a sink that accepts every call and attribute; calls of
  qt.*, plot.plot(...), matplotlib.use(...) become the sink;
* the script is cut at its first top-level statement that runs the scene (O.run, O.wait, O.reload, O.step):
  what follows is the script's own phases, replaced by one capped run of the probe;
* stepper 'depth': every GlobalStiffnessTimeStepper(...) becomes DepthTimeStepper() (its label kept, its other
  arguments dropped: the stepper as a user writes it); a script without one (a fixed O.dt) gets DepthTimeStepper()
  in its O.engines list, right before InteractionLoop;
* law 'nsd': Ip2_FrictMat_FrictMat_FrictPhys / _MindlinPhys become Ip2_FrictMat_FrictMat_NSDPhys (the en= of the
  original kept: a number or a MatchMaker; none: en = 1, as the linear law's elastic contact), their Law2
  Law2_ScGeom_NSDPhys_NSD (labels kept);
* text edits given per example (old, new) are applied first, to the source text.

rewrite() returns the new source and what it changed (Changes); a change asked for and not possible (no stepper
place, no FrictMat law to swap) raises ValueError naming it."""
import ast

RUN_CALLS = ("run", "wait", "reload", "step")
GUI_MODULES = ("qt",)
LINEAR_IP2 = ("Ip2_FrictMat_FrictMat_FrictPhys", "Ip2_FrictMat_FrictMat_MindlinPhys")
LINEAR_LAW2 = ("Law2_ScGeom_FrictPhys_CundallStrack", "Law2_ScGeom_MindlinPhys_Mindlin")
SINK = "_yade_examples_no_gui"

PRELUDE = f'''
class _YadeExamplesNoGui:
    """Accepts every call, attribute and item: what the script asked of the GUI."""
    def __getattr__(self, name):
        return self
    def __call__(self, *a, **k):
        return self
    def __setattr__(self, name, value):
        pass
    def __getitem__(self, key):
        return self
    def __setitem__(self, key, value):
        pass
{SINK} = _YadeExamplesNoGui()
'''


class Changes:
    """What rewrite() changed: steppers replaced, stepper inserted (bool), laws swapped (Ip2, Law2 counts), GUI
    calls removed, the statement the script was cut at (its source line, or None)."""

    def __init__(self):
        self.steppers_replaced = 0
        self.stepper_inserted = False
        self.ip2_swapped = self.law2_swapped = 0
        self.gui_removed = 0
        self.cut_at = None

    def __repr__(self):
        return "Changes(" + ", ".join(f"{k}={v!r}" for k, v in self.__dict__.items()) + ")"


def _name(node):
    """'a.b.c' for a Name/Attribute chain, else ''."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return ".".join(reversed(parts))
    return ""


def _sink():
    return ast.Name(id=SINK, ctx=ast.Load())


def _kept(call, names):
    return [k for k in call.keywords if k.arg in names]


class _Transformer(ast.NodeTransformer):
    def __init__(self, stepper, law, changes):
        self.stepper, self.law, self.c = stepper, law, changes

    def visit_ImportFrom(self, node):
        if node.module == "yade" and any(a.name in GUI_MODULES for a in node.names):
            self.c.gui_removed += 1
            rest = [a for a in node.names if a.name not in GUI_MODULES]
            binds = [ast.Assign(targets=[ast.Name(id=a.asname or a.name, ctx=ast.Store())], value=_sink())
                     for a in node.names if a.name in GUI_MODULES]
            return ([ast.ImportFrom(module="yade", names=rest, level=0)] if rest else []) + binds
        return node

    def visit_Call(self, node):
        self.generic_visit(node)
        f = _name(node.func)
        if f.split(".")[0] in GUI_MODULES or f in ("plot.plot", "matplotlib.use", "yade.plot.plot"):
            self.c.gui_removed += 1
            return _sink()
        if self.stepper == "depth" and f == "GlobalStiffnessTimeStepper":
            self.c.steppers_replaced += 1
            return ast.Call(func=ast.Name(id="DepthTimeStepper", ctx=ast.Load()), args=[],
                            keywords=_kept(node, ("label",)))
        if self.law == "nsd" and f in LINEAR_IP2:
            self.c.ip2_swapped += 1
            return ast.Call(func=ast.Name(id="Ip2_FrictMat_FrictMat_NSDPhys", ctx=ast.Load()), args=[],
                            keywords=_kept(node, ("label", "en")))
        if self.law == "nsd" and f in LINEAR_LAW2:
            self.c.law2_swapped += 1
            return ast.Call(func=ast.Name(id="Law2_ScGeom_NSDPhys_NSD", ctx=ast.Load()), args=[],
                            keywords=_kept(node, ("label",)))
        return node


def _runs_scene(stmt):
    """The top-level statement runs the scene: a call O.run/O.wait/O.reload/O.step outside a function or class."""
    if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return False
    return any(isinstance(n, ast.Call) and _name(n.func) in [f"O.{c}" for c in RUN_CALLS] for n in ast.walk(stmt))


def _insert_stepper(body, changes):
    """DepthTimeStepper() before InteractionLoop in the O.engines list (the last such assignment before the cut)."""
    for stmt in reversed(body):
        if isinstance(stmt, ast.Assign) and any(_name(t) == "O.engines" for t in stmt.targets) \
                and isinstance(stmt.value, ast.List):
            elts = stmt.value.elts
            at = [i for i, e in enumerate(elts) if isinstance(e, ast.Call) and _name(e.func) == "InteractionLoop"]
            if at:
                elts.insert(at[0], ast.Call(func=ast.Name(id="DepthTimeStepper", ctx=ast.Load()), args=[], keywords=[]))
                changes.stepper_inserted = True
                return
    raise ValueError("stepper: no O.engines = [...] list with an InteractionLoop to put DepthTimeStepper() before")


def rewrite(source, epilogue, stepper="shipped", law="shipped", edits=()):
    """The example's source rewritten (module docstring), ending in `epilogue` (source text: the probe's call).
    stepper: 'shipped' or 'depth'; law: 'shipped' or 'nsd'. Returns (new source, Changes)."""
    if stepper not in ("shipped", "depth"):
        raise ValueError(f"stepper: {stepper!r} is neither 'shipped' nor 'depth'")
    if law not in ("shipped", "nsd"):
        raise ValueError(f"law: {law!r} is neither 'shipped' nor 'nsd'")
    for old, new in edits:
        if old not in source:
            raise ValueError(f"edits: {old!r} is not in the script")
        source = source.replace(old, new)
    changes = Changes()
    tree = ast.parse(source)
    body = []
    for stmt in tree.body:
        if _runs_scene(stmt):
            changes.cut_at = ast.get_source_segment(source, stmt)
            break
        body.append(stmt)
    tree.body = body
    tree = _Transformer(stepper, law, changes).visit(tree)
    if stepper == "depth" and not changes.steppers_replaced:
        _insert_stepper(tree.body, changes)
    if law == "nsd" and not (changes.ip2_swapped and changes.law2_swapped):
        raise ValueError("law: no FrictMat contact law (Ip2 FrictPhys/MindlinPhys with its Law2) to swap for NSD")
    ast.fix_missing_locations(tree)
    return PRELUDE + ast.unparse(tree) + "\n" + epilogue, changes
