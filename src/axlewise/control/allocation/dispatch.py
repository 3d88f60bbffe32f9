"""How compiled code calls a strategy: by its machine-code address, or by a built-in's id.

The simulation kernel calls the strategy of a run through :func:`call_strategy`, an indirect
call to the address of the strategy's own compiled (and disk-cached) code, passed to the loop as
an integer (:func:`strategy_address`). So the loop does not depend on any strategy when it is
compiled: it is cached once for all strategies, built-in or third-party; each strategy compiles
on its own, in parallel with the loop on a cold cache, and only when it is first used. A direct
call (numba's default) would make every strategy part of the loop's own compilation, which cost
~60 % of the kernel's cold compile with the eight built-ins (issue 10, measured).

:func:`allocate_builtin` calls a built-in by its integer id (``BUILTIN``); it is kept for
compiled code of others and for tests.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from numba import njit, types
from numba.core import cgutils
from numba.core import config as _numba_config
from numba.extending import intrinsic

from ...errors import InputError
from .efu import efu
from .ilplm import ilplm, ilplm_exact, ilplm_study
from .margin import ilplm_margin, plm_margin
from .plm import plm
from .weighted import plm_weighted

#: built-in strategy functions in id order; ids are positions in this tuple (append only:
#: efu 0, plm 1, ilplm 2, ilplm-exact 3, ilplm-study 4, plm-margin 5, plm-weighted 6,
#: ilplm-margin 7)
BUILTIN = (efu, plm, ilplm, ilplm_exact, ilplm_study, plm_margin, plm_weighted, ilplm_margin)
NO_BUILTIN_ID = -1


def builtin_id(fn) -> int:
    """Id of a compiled strategy function for :func:`allocate_builtin`, or ``NO_BUILTIN_ID``.

    Resolved by identity, so a built-in registered under another name keeps the cached path.
    """
    for k, f in enumerate(BUILTIN):
        if fn is f:
            return k
    return NO_BUILTIN_ID


@njit(cache=True)
def allocate_builtin(strategy_id, prob, request_n, time_s, params, state, out):
    """Call built-in strategy ``strategy_id`` (shared signature, see :mod:`.registry`)."""
    if strategy_id == 0:
        return efu(prob, request_n, time_s, params, state, out)
    if strategy_id == 1:
        return plm(prob, request_n, time_s, params, state, out)
    if strategy_id == 2:
        return ilplm(prob, request_n, time_s, params, state, out)
    if strategy_id == 3:
        return ilplm_exact(prob, request_n, time_s, params, state, out)
    if strategy_id == 5:
        return plm_margin(prob, request_n, time_s, params, state, out)
    if strategy_id == 6:
        return plm_weighted(prob, request_n, time_s, params, state, out)
    if strategy_id == 7:
        return ilplm_margin(prob, request_n, time_s, params, state, out)
    return ilplm_study(prob, request_n, time_s, params, state, out)


#: numba type of every strategy's return value (a status code) and of the address argument
STATUS_TYPE = types.int64


if _numba_config.DISABLE_JIT:

    def call_strategy(address, prob, request_n, time_s, params, state, out):
        """Plain-Python stand-in under ``NUMBA_DISABLE_JIT``: ``address`` is the function."""
        return address(prob, request_n, time_s, params, state, out)

else:

    @intrinsic
    def call_strategy(typingctx, address, prob, request_n, time_s, params, state, out):
        """Call the compiled strategy at machine-code ``address`` (from :func:`strategy_address`).

        Same arguments and status as a strategy (:mod:`.registry`). The callee must have been
        compiled for exactly these argument types and return an int64, which
        :func:`strategy_address` checks; an exception raised inside it propagates as from a direct
        call.
        """
        if not isinstance(address, types.Integer):
            return None
        sig = STATUS_TYPE(address, prob, request_n, time_s, params, state, out)

        def codegen(context, builder, signature, args):
            argtys = signature.args[1:]
            fnty = context.call_conv.get_function_type(STATUS_TYPE, argtys)
            fn = builder.inttoptr(args[0], fnty.as_pointer())
            status, res = context.call_conv.call_function(
                builder, fn, STATUS_TYPE, argtys, args[1:]
            )
            with cgutils.if_unlikely(builder, status.is_error):
                context.call_conv.return_status_propagate(builder, status)
            return res

        return sig, codegen


_AS_INT64: dict = {}  # strategy function -> its int64-status wrapper (this process)


def _as_int64(fn):
    import numpy as np

    @njit
    def as_int64(prob, request_n, time_s, params, state, out):
        return np.int64(fn(prob, request_n, time_s, params, state, out))

    return as_int64


def strategy_address(fn: Callable, arg_types: Sequence, name: str = "strategy") -> int:
    """Machine-code address of strategy ``fn`` compiled for ``arg_types`` (compiled or loaded).

    ``arg_types``: the numba types of ``(prob, request_n, time_s, params, state, out)`` as the
    kernel passes them. The dispatcher keeps the code alive, so the address stays valid for the
    process. ``name`` is the registered name, for the message when ``fn`` cannot serve.

    Raises
    ------
    InputError
        When ``fn`` is not a numba-compiled function, does not compile for the shared
        signature, or does not return an integer status.
    """
    from numba.core.errors import NumbaError

    if _numba_config.DISABLE_JIT:
        return fn  # the loop is plain Python too: it calls the function (call_strategy)
    arg_types = tuple(arg_types)
    if not (hasattr(fn, "compile") and hasattr(fn, "overloads")):
        raise InputError(
            "a strategy must be a numba @njit function with the shared signature "
            "(axlewise.control.allocation.registry)",
            location="strategy",
            value=f"{name} ({type(fn).__name__})",
        )
    try:
        fn.compile(arg_types)
        cres = fn.overloads[arg_types]
    except NumbaError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(
            f"the strategy does not compile for the shared signature: {first}",
            location="strategy",
            value=name,
        ) from None
    returned = cres.signature.return_type
    if returned != STATUS_TYPE and isinstance(returned, (types.Integer, types.Boolean)):
        # another integer (``return 0`` is Literal[int](0)): an int64 wrapper, compiled once
        # per process and function, keeps the indirect call's return slot exact
        if fn not in _AS_INT64:
            _AS_INT64[fn] = _as_int64(fn)
        return strategy_address(_AS_INT64[fn], arg_types, name)
    if returned != STATUS_TYPE or tuple(cres.signature.args) != arg_types:
        raise InputError(
            f"a strategy returns an integer status code, this one {returned} "
            f"for arguments {cres.signature.args}",
            location="strategy",
            value=name,
        )
    return int(cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name))
