"""Checks that keep the library's documented layout true.

  test_library_layout.py umbrella SOURCE_DIR  include/humanfit/humanfit.h includes every
      public header (<module>/include/humanfit/<module>/*.h, internal/ excluded) and
      nothing that does not exist
  test_library_layout.py readme SOURCE_DIR    the README's library program is
      examples/fit_scan_file.cpp from its first #include on
"""
import pathlib
import re
import sys

MODULES = ["core", "render", "bodymodel", "spectral", "fitting", "registration"]


def check_umbrella(source):
    umbrella = (source / "include/humanfit/humanfit.h").read_text()
    included = set(re.findall(r'^#include "([^"]+)"', umbrella, re.M))
    public = {f"humanfit/{m}/{h.name}" for m in MODULES for h in (source / m / "include/humanfit" / m).glob("*.h")}
    generated = {"humanfit/version.h"}
    problems = [f"humanfit.h does not include {h}" for h in sorted(public - included)]
    problems += [f"humanfit.h includes {h}, which is not a public header" for h in sorted(included - public - generated)]
    return problems, f"{len(public)} public headers, all in humanfit.h"


def check_readme(source):
    readme = (source / "README.md").read_text()
    program = (source / "examples/fit_scan_file.cpp").read_text()
    code = program[program.index("#include"):]
    blocks = re.findall(r"```cpp\n(.*?)```", readme, re.S)
    if code in blocks:
        return [], "README shows examples/fit_scan_file.cpp"
    return ["README.md has no ```cpp block equal to examples/fit_scan_file.cpp from its first #include"], ""


def main():
    check, source = sys.argv[1], pathlib.Path(sys.argv[2])
    problems, success = {"umbrella": check_umbrella, "readme": check_readme}[check](source)
    for problem in problems:
        print("FAILED:", problem)
    if not problems:
        print("ok:", success)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
