"""Process-wide numba settings, applied once when :mod:`axlewise` is imported.

Non-atomic reference counting
    Every array (also inside a NamedTuple of arrays) handed to a compiled call is reference
    counted with an atomic increment and decrement; in the closed loop that traffic cost
    25-33 % of the time (issue 10, measured). numba keeps the counter update in one
    LLVM-generated helper (``numba.core.runtime.nrtdynmod``), compiled when its runtime starts;
    we replace it with a plain load/add/store before that happens. This is safe for axlewise's
    process model: its compiled functions hold the GIL (none is ``nogil`` or ``parallel``), so
    no two threads ever update a count at once; parallel runs are processes (spawn pool, Dask
    workers), each with its own counters. It applies to all numba code in the process, so
    code of your own that runs numba in parallel threads (``nogil=True``, ``parallel=True``)
    beside axlewise should set ``AXLEWISE_ATOMIC_REFCOUNT=1`` in the environment, which keeps
    numba's atomic counters. Nothing changes if numba's runtime had already started before
    axlewise was imported (then the counters stay atomic); :data:`NON_ATOMIC_REFCOUNT` tells
    which mode is active.

Inlined reference counts (same switch)
    numba marks its ``NRT_incref`` / ``NRT_decref`` helpers ``noinline`` so that its
    count-pruning pass sees every count as a call; that pass runs after a cheap -O0 pass that
    inlines only ``alwaysinline`` functions and before the full -O3 one. We drop the mark: the
    pruning is unchanged, and the counts it leaves (in the closed loop, arrays read out of the
    NamedTuples inside the inlined step) become a null test and a load/add/store in place
    instead of an out-of-line call that also forces LLVM to reload what it held in registers
    (~10 % of the loop's time went to those calls; docs/model.md §4.13). The generated code
    changes, not what it computes: results are bit-identical.

Inlining without quadratic copies
    numba inlines an ``inline="always"`` callee by deep-copying its IR twice per call site, one
    block at a time, and every block refers to the function's scope, which holds every variable:
    each block's copy copies the whole scope again, so a copy costs blocks x variables. The
    closed loop inlines ~390 call sites of large callees, and these copies were over half of
    its cold compile (issue 10, measured). :func:`share_inline_copy_memo` recompiles numba's
    ``InlineWorker.inline_ir`` with one deepcopy memo per IR copy, so the scope is copied once
    per copy, as it is shared once in the original IR. The copy is equal to numba's (one scope
    object instead of equal per-block copies of it; numba asserts they are equal), so the
    compiled code is the same; if numba's source no longer matches the expected lines the
    patch is skipped and numba stays as it is (:data:`SHARED_INLINE_MEMO` tells).

One front end per inlined function
    For every call site of an ``inline="always"`` function numba runs the whole untyped front
    end (bytecode to IR, its passes, and the inlining inside the callee again) afresh, although
    the result is the same each time and is only read: ``inline_ir`` copies it before it
    changes anything. :func:`reuse_inline_front_end` keeps the result per function and compile
    context (flags, locals, typing and target contexts) for the process, so each function's
    front end runs once; the call site gets the same copy of the same IR as before. Its only
    caller (numba's ``InlineInlinables``) drops the second, unchanged copy of the callee that
    ``inline_ir`` returns, so that copy is not made.

SSA rewrites of the blocks that hold the variable
    numba rebuilds SSA form one multiply-assigned variable at a time, and each of them walks
    every statement of the function twice; after the closed loop's inlining that is ~260
    variables x ~8 000 statements, ~18 % of its cold compile. :func:`sparse_ssa_rewrites`
    indexes once which blocks mention each variable and rewrites only those; every other
    block is passed on as it is, which is all numba's handlers do with a block that neither
    defines nor uses the variable. The phi nodes, the fresh names and their order are the
    same (tests/unit/sim/test_numba_patches.py compares the IR).

Equal compile flags compared once
    numba's overload templates look their implementations up in a cache keyed by the compile
    flags, and ``TargetConfig.__eq__`` rebuilds two dicts of all ~30 options per comparison:
    ~330 000 comparisons, ~15 % of the closed loop's cold compile. :func:`fast_flags_equality`
    answers "equal" at once when both hold the same explicitly set values (then every option
    is equal), and falls back to numba's full comparison otherwise. numba's hash of the flags
    is a hash of the sorted option *names* (sorting a dict sorts its keys), the same for every
    flags object of a class: it is computed once per class.

A disk cache that cannot go stale
    numba checks a cached function against its own source file only, so a change in a function
    it calls from another module leaves a stale machine-code copy in use. axlewise therefore
    keeps numba's cache in a folder named after a hash of all of its own source files
    that compiled code can depend on (all but the layers in :data:`NOT_COMPILED`)
    (``~/.cache/axlewise/numba-<hash>``, or under ``$XDG_CACHE_HOME``, ``$AXLEWISE_CACHE_DIR``
    or ``$NUMBA_CACHE_DIR`` when set): any change to any module compiles everything afresh once,
    an unchanged installation loads everything. The few most recent folders are kept.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

#: True when numba's reference counts are plain (non-atomic) updates in this process
NON_ATOMIC_REFCOUNT = False
#: True when numba's inliner copies a callee's IR with one memo per copy (see the module doc)
SHARED_INLINE_MEMO = False
#: folder of numba's disk cache in this process (None: numba's default, next to the sources)
CACHE_DIR: Path | None = None
KEEP_CACHES = 4  # most recent cache folders kept (other versions or checkouts in use)


def _non_atomic_inc_dec(module, op, ordering):
    # same contract as numba's _define_atomic_inc_dec: returns the *new* count (numba's own
    # debugging switch _disable_atomicity returns the old one, which would skip destructors)
    from llvmlite import ir
    from numba.core.runtime import nrtdynmod

    word = nrtdynmod._word_type
    fn = ir.Function(module, ir.FunctionType(word, [word.as_pointer()]), name=f"nrt_atomic_{op}")
    [ptr] = fn.args
    builder = ir.IRBuilder(fn.append_basic_block())
    new = getattr(builder, op)(builder.load(ptr), ir.Constant(word, 1))
    builder.store(new, ptr)
    builder.ret(new)
    return fn


def _inlinable(define):
    # numba marks NRT_incref/NRT_decref ``noinline`` so that its reference-count pruning pass
    # (run after a cheap -O0 pass that inlines only ``alwaysinline`` functions) still sees them
    # as calls; lifting the mark keeps that pass as it is and lets the full -O3 pass after it
    # inline the counts that remain (a null test and a load/add/store) instead of calling out
    def wrapped(module, atomic):
        define(module, atomic)
        for fn in module.functions:
            if fn.name in ("NRT_incref", "NRT_decref") and "noinline" in fn.attributes:
                fn.attributes.discard("noinline")

    wrapped.__wrapped__ = define
    return wrapped


def configure() -> bool:
    """Switch numba to non-atomic reference counts unless disabled or too late; returns the mode."""
    global NON_ATOMIC_REFCOUNT
    if os.environ.get("AXLEWISE_ATOMIC_REFCOUNT", "0") not in ("", "0"):
        return NON_ATOMIC_REFCOUNT
    try:
        from numba.core.runtime import nrt, nrtdynmod
    except ImportError:  # pragma: no cover - numba layout changed: keep its defaults
        return NON_ATOMIC_REFCOUNT
    if getattr(nrt.rtsys, "_init", True) or not hasattr(nrtdynmod, "_define_atomic_inc_dec"):
        return NON_ATOMIC_REFCOUNT  # the runtime already compiled its helpers
    nrtdynmod._define_atomic_inc_dec = _non_atomic_inc_dec
    nrtdynmod._define_nrt_incref = _inlinable(nrtdynmod._define_nrt_incref)
    nrtdynmod._define_nrt_decref = _inlinable(nrtdynmod._define_nrt_decref)
    NON_ATOMIC_REFCOUNT = True
    return NON_ATOMIC_REFCOUNT


# numba's nested copy_ir, as it reads in InlineWorker.inline_ir after dedenting the method
_COPY_IR_OLD = """\
        kernel_copy.blocks = {}
        for block_label, block in the_ir.blocks.items():
            new_block = copy.deepcopy(the_ir.blocks[block_label])
"""
_COPY_IR_NEW = """\
        kernel_copy.blocks = {}
        memo = {}  # axlewise: one memo per IR copy, so the shared scope is copied once
        for block_label, block in the_ir.blocks.items():
            new_block = copy.deepcopy(the_ir.blocks[block_label], memo)
"""

# the second copy inline_ir makes, returned for callers that need the callee's IR unchanged
_KEEP_ORIGINAL = "    callee_ir_original = copy_ir(callee_ir)\n"
_NO_ORIGINAL = "    callee_ir_original = None  # axlewise: the caller drops it\n"


def share_inline_copy_memo() -> bool:
    """Recompile numba's ``InlineWorker.inline_ir`` so one IR copy uses one deepcopy memo.

    Returns whether the patch is active; a numba whose source differs is left unpatched.
    """
    global SHARED_INLINE_MEMO
    if SHARED_INLINE_MEMO:
        return True
    import inspect
    import textwrap

    try:
        from numba.core import inline_closurecall as icc

        method = icc.InlineWorker.inline_ir
        lines, first = inspect.getsourcelines(method)
        # blank lines in front keep numba's line numbers in tracebacks
        src = "\n" * (first - 1) + textwrap.dedent("".join(lines))
        filename = inspect.getsourcefile(method) or "<numba>"
    except (ImportError, AttributeError, OSError, TypeError):  # pragma: no cover
        return False
    if src.count(_COPY_IR_OLD) != 1:  # pragma: no cover - another numba: keep its own
        return False
    src = src.replace(_COPY_IR_OLD, _COPY_IR_NEW)

    def build(source):
        namespace: dict = {}
        exec(compile(source, filename, "exec"), icc.__dict__, namespace)
        fn = namespace[method.__name__]
        fn.__wrapped__ = method
        return fn

    icc.InlineWorker.inline_ir = build(src)
    if src.count(_KEEP_ORIGINAL) == 1:
        # for reuse_inline_front_end's inline_function, whose caller drops the unmutated copy
        icc.InlineWorker._inline_ir_no_original = build(src.replace(_KEEP_ORIGINAL, _NO_ORIGINAL))
    SHARED_INLINE_MEMO = True
    return True


#: True when numba's inliner reuses a function's front-end IR (see the module doc)
REUSED_INLINE_FRONT_END = False
_FRONT_ENDS: dict = {}  # (function, contexts, flags, locals) -> untyped IR, read only


def reuse_inline_front_end() -> bool:
    """Memoise the front end of ``InlineWorker.inline_function`` per function (module doc)."""
    global REUSED_INLINE_FRONT_END
    if REUSED_INLINE_FRONT_END:
        return True
    try:
        from numba.core import inline_closurecall as icc

        original = icc.InlineWorker.inline_function
        icc.InlineWorker.run_untyped_passes  # noqa: B018 - the method it relies on
    except (ImportError, AttributeError):  # pragma: no cover
        return False

    def inline_function(self, caller_ir, block, i, function, arg_typs=None):
        if self.flags is None or arg_typs is not None:
            return original(self, caller_ir, block, i, function, arg_typs)
        try:
            self.flags.enable_ssa = False  # what run_untyped_passes sets, hit or miss
            key = (
                function,
                id(self.typingctx),
                id(self.targetctx),
                type(self.pipeline),
                # (some option values are unhashable; their reprs name every field)
                repr(sorted(self.flags.values().items())),
                repr(sorted((self.locals or {}).items())),
            )
        except Exception:  # flags or locals that do not sort or show: numba's own path
            return original(self, caller_ir, block, i, function, arg_typs)
        callee_ir = _FRONT_ENDS.get(key)
        if callee_ir is None:
            callee_ir = _FRONT_ENDS[key] = self.run_untyped_passes(function)
        # numba's InlineInlinables, the only caller, keeps the new blocks and drops the rest
        inline_ir = getattr(type(self), "_inline_ir_no_original", None) or type(self).inline_ir
        return inline_ir(self, caller_ir, block, i, callee_ir, function.__code__.co_freevars)

    inline_function.__wrapped__ = original
    icc.InlineWorker.inline_function = inline_function
    REUSED_INLINE_FRONT_END = True
    return True


#: True when numba's SSA reconstruction rewrites only the blocks that mention a variable
SPARSE_SSA = False
_SSA_OCCURS: list = []  # per _run_ssa in progress: variable name -> labels of its blocks


def sparse_ssa_rewrites() -> bool:
    """Let numba's SSA reconstruction skip blocks without the variable (module doc)."""
    global SPARSE_SSA
    if SPARSE_SSA:
        return True
    try:
        from numba.core import ir, ssa

        run_ssa, rewrite = ssa._run_ssa, ssa._run_block_rewrite
        handlers = (ssa._FreshVarHandler, ssa._FixSSAVars)
    except (ImportError, AttributeError):  # pragma: no cover - another numba
        return False

    def _run_ssa(blocks):
        occurs: dict = {}
        for label, blk in blocks.items():
            for stmt in blk.body:
                for var in stmt.list_vars():
                    occurs.setdefault(var.name, set()).add(label)
        _SSA_OCCURS.append(occurs)
        try:
            return run_ssa(blocks)
        finally:
            _SSA_OCCURS.pop()

    def _run_block_rewrite(blocks, states, handler):
        varname = states.get("varname")
        if not _SSA_OCCURS or varname is None or type(handler) not in handlers:
            return rewrite(blocks, states, handler)
        labels = _SSA_OCCURS[-1].get(varname, ())
        newblocks = {}
        for label, blk in blocks.items():
            if label in labels:
                newblocks.update(rewrite({label: blk}, states, handler))
            else:  # what the handlers make of a block without the variable
                newblk = ir.Block(scope=blk.scope, loc=blk.loc)
                newblk.body = list(blk.body)
                newblocks[label] = newblk
        return newblocks

    _run_ssa.__wrapped__ = run_ssa
    _run_block_rewrite.__wrapped__ = rewrite
    ssa._run_ssa = _run_ssa
    ssa._run_block_rewrite = _run_block_rewrite
    SPARSE_SSA = True
    return True


def fast_flags_equality() -> bool:
    """Give numba's ``TargetConfig.__eq__`` a fast path for equal explicit values (module doc)."""
    try:
        from numba.core.targetconfig import TargetConfig
    except ImportError:  # pragma: no cover
        return False
    full = TargetConfig.__eq__
    if getattr(full, "_axlewise", False):
        return True

    def __eq__(self, other):
        if self is other or (type(self) is type(other) and self._values == other._values):
            return True
        return full(self, other)

    # numba's hash is hash(tuple(sorted(self.values()))), and sorting a dict sorts its keys:
    # the option names, fixed per class. The same number, without building the dict each time.
    hashes: dict = {}

    def __hash__(self):
        cls = type(self)
        h = hashes.get(cls)
        if h is None:
            h = hashes[cls] = hash(tuple(sorted(self.values())))
        return h

    __eq__._axlewise = True
    __eq__.__wrapped__ = full
    __hash__.__wrapped__ = TargetConfig.__hash__
    TargetConfig.__eq__ = __eq__
    TargetConfig.__hash__ = __hash__
    return True


#: the layers above the loop (results, metrics, figures, report, sweeps, CLI): compiled code never
#: imports them (tests/unit/sim/test_numba_cache.py checks), so edits there keep the cache
NOT_COMPILED = (
    "plots",
    "report",
    "metrics",
    "experiments",
    "cli.py",
    "jobs.py",
    "results.py",
    "io.py",
)


def source_hash(root: Path | None = None, exclude: tuple[str, ...] = NOT_COMPILED) -> str:
    """SHA-256 (hex, 16 digits) over the relative paths and contents of the package's ``.py`` files.

    ``root`` defaults to the installed axlewise package; files or folders named in ``exclude``
    (top level; default :data:`NOT_COMPILED`) are left out. The run keys use it too, with fewer
    exclusions (:func:`axlewise.experiments.hashing.code_hash`).
    """
    root = Path(__file__).resolve().parent if root is None else Path(root)
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        rel = f.relative_to(root)
        if rel.parts[0] in exclude or "__pycache__" in rel.parts:
            continue
        h.update(str(rel).encode())
        h.update(b"\0")
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def configure_cache() -> Path | None:
    """Point numba's disk cache at the folder of this source version (see the module doc)."""
    global CACHE_DIR
    base = os.environ.get("AXLEWISE_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        base = str(Path(xdg) / "axlewise")
    folder = Path(base) / f"numba-{source_hash()}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        os.utime(folder)  # most recently used first when pruning
    except OSError:
        return None  # not writable: numba's default cache next to the sources
    os.environ["NUMBA_CACHE_DIR"] = str(folder)  # for numba if not imported yet, and children
    import numba.core.config as nconfig

    nconfig.CACHE_DIR = str(folder)
    CACHE_DIR = folder
    _prune(folder)
    return folder


def _prune(current: Path) -> None:
    # drop old cache folders of other source versions (not touched for a day, beyond the newest)
    try:
        others = sorted(
            (p for p in current.parent.glob("numba-*") if p != current and p.is_dir()),
            key=lambda p: p.stat().st_mtime,
            reverse=True,
        )
        for p in others[KEEP_CACHES - 1 :]:
            if time.time() - p.stat().st_mtime > 86400:
                shutil.rmtree(p, ignore_errors=True)
    except OSError:
        pass


configure_cache()
configure()
share_inline_copy_memo()
reuse_inline_front_end()
sparse_ssa_rewrites()
fast_flags_equality()
