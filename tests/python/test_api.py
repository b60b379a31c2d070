"""The documented surface: docstrings on every function and result field,
type stubs that match the runtime signatures, a readable help()."""

import ast
import inspect
import pathlib
import pydoc

import stickslip

FUNCTIONS = ["simulate", "sweep", "ensemble", "synthesize", "identify", "optimize", "run",
             "validate", "params", "read_trace"]
RESULTS = [stickslip.Result, stickslip.SimulationResult, stickslip.SweepResult,
           stickslip.EnsembleResult, stickslip.SynthesisResult, stickslip.FitResult,
           stickslip.DesignResult, stickslip.Table, stickslip.Parameter]
STUB = pathlib.Path(stickslip.__file__).with_name("__init__.pyi")


def test_every_function_and_field_has_a_docstring():
    for name in FUNCTIONS:
        doc = inspect.getdoc(getattr(stickslip, name))
        assert doc and len(doc) > 40, name
    for cls in RESULTS + [stickslip.InputError, stickslip.RunError, stickslip.StickslipWarning]:
        assert inspect.getdoc(cls), cls.__name__
        for attr, value in vars(cls).items():
            if attr.startswith("_"):
                continue
            if isinstance(value, property) or inspect.isfunction(value):
                assert inspect.getdoc(value), f"{cls.__name__}.{attr} has no docstring"


def test_help_lists_the_keywords_with_their_defaults():
    text = pydoc.render_doc(stickslip.simulate, renderer=pydoc.plaintext)
    assert "mu=1" in text and "t_a=30" in text and "c0=<v(0)/r>" in text
    assert "kinetic friction coefficient" in text and "default 1" in text
    assert "SimulationResult" in pydoc.render_doc(stickslip, renderer=pydoc.plaintext)


def stub_functions():
    tree = ast.parse(STUB.read_text())
    return {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)}, \
           {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}


def test_stubs_match_the_runtime():
    functions, classes = stub_functions()
    for name in FUNCTIONS:
        node = functions[name]
        a = node.args
        stub = [x.arg for x in a.posonlyargs + a.args] + ["*"] * bool(a.kwonlyargs) + \
               [x.arg for x in a.kwonlyargs] + (["**" + a.kwarg.arg] if a.kwarg else [])
        runtime, star = [], False
        for p in inspect.signature(getattr(stickslip, name)).parameters.values():
            if p.kind is p.KEYWORD_ONLY and not star:
                runtime.append("*")
                star = True
            runtime.append("**" + p.name if p.kind is p.VAR_KEYWORD else p.name)
        assert stub == runtime, name
    for cls in RESULTS:
        stubbed = {n.name for base in cls.__mro__ if base.__name__ in classes
                   for n in classes[base.__name__].body if isinstance(n, ast.FunctionDef)}
        public = {k for k, v in vars(cls).items()
                  if not k.startswith("_") and (isinstance(v, property) or inspect.isfunction(v))}
        assert public <= stubbed, f"{cls.__name__}: not in the stub: {sorted(public - stubbed)}"
    assert set(stickslip.__all__) <= set(functions) | set(classes), "__all__ vs stub"
