"""Helpers for the tests of generated C: the compiler call and the strict compile check."""
import subprocess

from lie_reduce.codegen import CFLAGS
from lie_reduce.codegen.loader import compiler


def cc(*args, cwd=None):
    """Run the system C compiler; it must succeed and print nothing."""
    proc = subprocess.run([compiler(), *args], capture_output=True, text=True, cwd=cwd)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    return proc


def assert_compiles_strictly(out_dir, tmp_path):
    """Every generated .c compiles with the strict flags, and each header stands alone."""
    for source in sorted(out_dir.glob("*.c")):
        cc(*CFLAGS, "-c", str(source), "-o", str(tmp_path / (source.stem + ".o")))
    for header in sorted(out_dir.glob("*.h")):
        tu = tmp_path / f"only_{header.stem}.c"
        tu.write_text(f'#include "{header.name}"\nint main(void) {{ return 0; }}\n')
        cc(*CFLAGS, f"-I{out_dir}", str(tu), "-o", str(tmp_path / "a.out"))
