"""Build the installable add-on zip (Preferences > Add-ons > Install): the
package, the ctypes binding and the shrec library inside it.

usage: python3 blender_addon/build_zip.py LIBSHREC_FFI.so OUT.zip"""
import sys
import zipfile
from pathlib import Path

here = Path(__file__).resolve().parent
library, out = Path(sys.argv[1]), Path(sys.argv[2])
binding = here.parent / "rust_core" / "shrec-ffi" / "python" / "shrec_ffi.py"
out.parent.mkdir(parents=True, exist_ok=True)
with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
    for f in sorted((here / "shrec_blender").glob("*.py")):
        z.write(f, f"shrec_blender/{f.name}")
    z.write(binding, "shrec_blender/shrec_ffi.py")
    z.write(library, "shrec_blender/libshrec_ffi.so")
print(f"{out}: {out.stat().st_size} bytes")
