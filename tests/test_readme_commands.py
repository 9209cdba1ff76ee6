"""Every command in the code blocks of README.md (and of the docs it sends a new user to) runs as
written: each is checked without doing its work, so a flag, subcommand, scene, module, script or
extra that does not exist fails here.

- `surf-sim ARGS` (and `cargo run --release --bin surf-sim -- ARGS`): the CLI parses ARGS with
  `--help` appended (clap stops at the first argument it does not know, before the help), and a
  scene named as the first argument of a subcommand is a built-in one;
- `python -m MODULE ARGS`, `python3 SCRIPT ARGS`: the module's or script's own argparse parser
  accepts ARGS (the run stops right after `parse_args`);
- `pip install .[EXTRAS]`: every extra is in pyproject.toml;
- `bash SCRIPT`: the script exists and `bash -n` parses it;
- the README's Python block runs as written.

A command of a kind not listed here fails the test until a check is added for it.
"""

import os
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / "target" / "release" / "surf-sim"
DOCS = ["README.md", "docs/usage.md", "docs/performance.md", "docs/results.md"]
# Docs whose prose quotes commands (checked by option names only); docs/performance_history.md
# is a record of past builds and keeps their commands as they were.
INLINE_DOCS = ["docs/validation.md", "docs/accuracy.md", "docs/accuracy_front.md", "docs/stress.md"]
SCENE_FIRST = {"run", "check", "show", "bench", "baseline", "stress", "front-case"}
SUBCOMMANDS = SCENE_FIRST | {"scenes", "ode-model", "validate"}

# Runs a module or a script up to its argparse parse and no further: exit 0 if the parser took
# the arguments, 2 (argparse's own message) if not, 3 if the code never called parse_args. In
# "flags" mode only the option names are checked (known, and the required ones given), for the
# commands in the prose whose values are placeholders (`--seed S`, `--policy ...`).
DRY_PARSE = """
import argparse, runpy, sys

class Parsed(BaseException):
    pass

parse_args = argparse.ArgumentParser.parse_args

def parse_then_stop(self, args=None, namespace=None):
    if mode == "flags":
        args = sys.argv[1:] if args is None else args
        names = [a.split("=")[0] for a in args if a.startswith("--")]
        unknown = [a for a in names if a not in self._option_string_actions]
        missing = [
            a.option_strings[0]
            for a in self._actions
            if a.required and a.option_strings and not set(a.option_strings) & set(names)
        ]
        if unknown or missing:
            print(f"unknown options {unknown}, required options missing {missing}", file=sys.stderr)
            sys.exit(2)
    else:
        parse_args(self, args, namespace)
    raise Parsed

argparse.ArgumentParser.parse_args = parse_then_stop
mode, kind, target, *args = sys.argv[1:]
sys.argv = [target, *args]
try:
    if kind == "-m":
        runpy.run_module(target, run_name="__main__", alter_sys=True)
    else:
        runpy.run_path(target, run_name="__main__")
except Parsed:
    sys.exit(0)
sys.exit(3)
"""


def code_blocks(path):
    """(language, first line number, text) of each fenced block."""
    text = (ROOT / path).read_text()
    for m in re.finditer(r"^```(\w*)\n(.*?)^```", text, re.S | re.M):
        yield m.group(1), text[: m.start()].count("\n") + 2, m.group(2)


def shell_commands(block):
    """Each simple command of a shell line as an argv list: comments dropped, split at `&&`, `;`
    and `|`, redirections and leading VAR=value dropped."""
    lex = shlex.shlex(block, posix=True, punctuation_chars=True)
    lex.whitespace_split = True
    commands, argv, skip_next = [], [], False
    for token in lex:
        if skip_next:
            skip_next = False
        elif token in ("&&", "||", ";", "|"):
            commands.append(argv)
            argv = []
        elif token in (">", ">>", "<"):
            skip_next = True
        else:
            argv.append(token)
    commands.append(argv)
    out = []
    for argv in commands:
        while argv and re.fullmatch(r"[A-Z_][A-Z0-9_]*=.*", argv[0]):
            argv = argv[1:]
        if argv:
            out.append(argv)
    return out


def documented_commands():
    cases = []
    for doc in DOCS:
        for lang, first, text in code_blocks(doc):
            if lang not in ("bash", "sh"):
                continue
            command, start = "", None
            for n, line in enumerate(text.split("\n"), first):
                start = n if start is None else start
                if line.endswith("\\"):
                    command += line[:-1] + " "
                    continue
                for argv in shell_commands(command + line):
                    cases.append(pytest.param(argv, id=f"{doc}:{start}: {' '.join(argv)[:60]}"))
                command, start = "", None
    return cases


def inline_commands():
    """The commands quoted in the prose (`python -m baselines.train --algo sac ...`), which may
    run over a line break and hold placeholders for values."""
    cases = []
    for doc in DOCS + INLINE_DOCS:
        text = re.sub(
            r"^```.*?^```",
            lambda m: "\n" * m.group(0).count("\n"),
            (ROOT / doc).read_text(),
            flags=re.S | re.M,
        )
        for m in re.finditer(r"`([^`]+)`", text):
            words = m.group(1).split()
            if (
                words[:2] in (["python", "-m"], ["python3", "-m"])
                and len(words) > 2
                or words[:1] == ["surf-sim"]
            ):
                line = text[: m.start()].count("\n") + 1
                cases.append(pytest.param(words, id=f"{doc}:{line}: {' '.join(words)[:60]}"))
    return cases


def surf_sim_options(args):
    """The long options the CLI's help lists for the subcommand in args (and the global ones)."""
    sub = [a for a in args if a in SUBCOMMANDS][:1]
    res = subprocess.run([str(BIN), *sub, "--help"], capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 0, f"surf-sim has no subcommand {sub}:\n{res.stderr}"
    return set(re.findall(r"(--[a-z][a-z0-9-]*)", res.stdout)) | {"--threads", "--help"}


def builtin_scenes():
    out = subprocess.run([str(BIN), "scenes"], capture_output=True, text=True, check=True).stdout
    return {line.split()[0] for line in out.splitlines() if line.strip()}


def check_surf_sim(args):
    if not BIN.exists():
        pytest.fail(f"{BIN} is missing: run `cargo build --release` first")
    res = subprocess.run([str(BIN), *args, "--help"], capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 0, f"surf-sim does not accept {args}:\n{res.stderr}"
    # the first argument after the subcommand, if a bare name, is a built-in scene (or a list)
    sub = next((i for i, a in enumerate(args) if a in SCENE_FIRST), None)
    if sub is not None and sub + 1 < len(args) and not args[sub + 1].startswith("-"):
        known = builtin_scenes()
        for scene in args[sub + 1].split(","):
            if not scene.endswith(".toml"):
                assert scene in known, f"no built-in scene {scene!r} (built-in: {sorted(known)})"


def check_python(args, mode="parse"):
    if args[:2] == ["-m", "venv"]:
        return
    if args[:3] == ["-m", "pip", "install"]:
        return check_pip_install(args[3:])
    if args[:2] == ["-m", "pytest"]:
        return
    if args[0] == "-m":
        kind, target = "-m", args[1]
        top = target.split(".")[0]
        assert (ROOT / top).is_dir(), f"no package {top} in the checkout"
    else:
        kind, target = "path", args[0]
        assert (ROOT / target).is_file(), f"no script {target}"
    res = subprocess.run(
        [sys.executable, "-c", DRY_PARSE, mode, kind, target, *args[2 if kind == "-m" else 1 :]],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert res.returncode == 0, f"{target} does not take {args}:\n{res.stderr[-3000:]}"


def check_pip_install(args):
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    targets = [a for a in args if not a.startswith("-")]
    assert targets, args
    for target in targets:
        m = re.fullmatch(r"\.(?:\[([\w,-]+)\])?", target)
        assert m, f"pip installs {target!r}, not this checkout"
        for extra in (m.group(1) or "").split(","):
            assert not extra or extra in extras, f"no extra {extra!r} in pyproject.toml ({sorted(extras)})"


def check_bash(args):
    script = ROOT / args[0]
    assert script.is_file(), f"no script {args[0]}"
    res = subprocess.run(["bash", "-n", str(script)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def check_cargo(args):
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())
    assert args[0] in ("run", "build", "test", "bench", "install"), f"cargo {args[0]}: no check for it"
    if "--bin" in args:
        name = args[args.index("--bin") + 1]
        assert name in [b["name"] for b in cargo["bin"]], f"no binary {name}"
    if args[0] == "run":
        assert "--" in args, "cargo run without `--` before the program's arguments"
        check_surf_sim(args[args.index("--") + 1 :])


@pytest.mark.parametrize("argv", documented_commands())
def test_documented_command_is_accepted(argv):
    cmd, args = argv[0], argv[1:]
    if cmd == "surf-sim":
        check_surf_sim(args)
    elif cmd in ("python", "python3"):
        check_python(args)
    elif cmd == "pip":
        assert args[0] == "install", argv
        check_pip_install(args[1:])
    elif cmd == "bash":
        check_bash(args)
    elif cmd == "cargo":
        check_cargo(args)
    elif cmd in (".", "source"):
        assert args == [".venv/bin/activate"], argv
    elif cmd == "export":
        assert len(args) == 1 and args[0].startswith("PATH="), argv
    elif cmd == "git":
        assert args[:2] == ["worktree", "add"], argv
    else:
        pytest.fail(f"no check for the command {cmd!r} ({argv}): add one to this test")


@pytest.mark.parametrize("words", inline_commands())
def test_quoted_command_names_only_options_that_exist(words):
    if words[0] == "surf-sim":
        if not BIN.exists():
            pytest.fail(f"{BIN} is missing: run `cargo build --release` first")
        if not any(w in SUBCOMMANDS for w in words[1:]):
            pytest.skip("a subcommand named in prose, not a command line")
        known = surf_sim_options(words[1:])
        unknown = [w.split("=")[0] for w in words if w.startswith("--") and w.split("=")[0] not in known]
        assert not unknown, f"surf-sim has no option {unknown}"
    else:
        check_python(words[1:], mode="flags")


def test_the_checks_catch_a_wrong_flag_a_wrong_subcommand_and_a_wrong_scene():
    for bad in (["baseline", "--no-such-flag"], ["no-such-command"], ["check", "no_such_scene"]):
        with pytest.raises(AssertionError):
            check_surf_sim(bad)
    with pytest.raises(AssertionError):
        check_python(["-m", "baselines.evaluate", "--no-such-flag"])
    with pytest.raises(AssertionError):
        check_pip_install([".[no-such-extra]"])
    with pytest.raises(AssertionError):  # the required --out missing
        check_python(["-m", "baselines.train", "--algo", "sac", "--seed", "S"], mode="flags")


def test_the_readme_has_the_two_quick_start_commands():
    blocks = [text for lang, _, text in code_blocks("README.md") if lang == "bash"]
    quick = [argv for line in blocks[1].splitlines() for argv in shell_commands(line)]
    main_job = ["cargo", "run", "--release", "--bin", "surf-sim", "--", "baseline"]
    assert quick == [main_job, ["bash", "scripts/check"]]


def test_the_readme_python_block_runs(tmp_path):
    (block,) = [text for lang, _, text in code_blocks("README.md") if lang == "python"]
    # from a folder of its own, with a cache of its own for the relaxed flow the env makes
    env = {**os.environ, "SURF_ENV_CACHE_DIR": str(tmp_path / "cache")}
    res = subprocess.run(
        [sys.executable, "-c", block], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600
    )
    assert res.returncode == 0, res.stderr[-3000:]
