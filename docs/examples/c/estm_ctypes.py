"""The ESTM's right-hand side from Python through ctypes, with the C that `codegen -- c` writes.

From the repository root:
    cargo run -p codegen -- c models/estm.ctc --out out --params models/estm.toml
    cc -std=c99 -O2 -shared -fPIC out/estm.c -lm -o out/libestm.so
    python3 docs/examples/c/estm_ctypes.py out/libestm.so
"""
import ctypes
import sys

lib = ctypes.CDLL(sys.argv[1] if len(sys.argv) > 1 else "./libestm.so")


def names(symbol):
    """A NULL-terminated `const char *const NAME[]` table of the library, as a list."""
    base = ctypes.addressof(ctypes.c_char_p.in_dll(lib, symbol))
    size = ctypes.sizeof(ctypes.c_char_p)
    out = []
    while (s := ctypes.c_char_p.from_address(base + len(out) * size).value) is not None:
        out.append(s.decode())
    return out


states, inputs = names("estm_state_names"), names("estm_input_names")


class Params(ctypes.Structure):
    # One double per parameter, in declaration order (the ESTM's names are all C fields).
    _fields_ = [(n, ctypes.c_double) for n in names("estm_param_names")]


Vec = ctypes.POINTER(ctypes.c_double)
lib.estm_default_params.restype = Params
lib.estm_validate.argtypes = [ctypes.POINTER(Params)]
lib.estm_require_message.restype = ctypes.c_char_p
lib.estm_rhs.argtypes = [Vec, Vec, ctypes.POINTER(Params), Vec]

p = lib.estm_default_params()  # models/estm.toml
p.vx = 25.0  # forward speed [m/s]
bad = lib.estm_validate(ctypes.byref(p))
if bad:
    sys.exit(lib.estm_require_message(bad).decode())
x = (ctypes.c_double * len(states))(0.1, 0.0, 0.02, 0.0, 0.0, 0.05, 0.0, 0.0)
u = (ctypes.c_double * max(len(inputs), 1))(0.0)
xdot = (ctypes.c_double * len(states))()
lib.estm_rhs(x, u, ctypes.byref(p), xdot)
for name, v in zip(states, xdot):
    print(f"d{name}/dt = {v!r}")
