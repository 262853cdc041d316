"""The command line imports only the command it runs, and lists every command in --help."""

from __future__ import annotations

import subprocess
import sys

from flexair.cli import COMMANDS, build_parser


def test_every_command_summary_matches_its_module_help():
    parser = build_parser()  # without argv: every module registers its full parser
    helps = {action.dest: action.help
             for action in parser._subparsers._group_actions[0]._choices_actions}
    assert helps == COMMANDS


def test_running_a_command_imports_only_that_command_module():
    code = ("import sys; from flexair.cli import main; main(['model', 'loop-link', '--json']); "
            "print(sorted(m for m in sys.modules if m.startswith(('flexair.commands.', "
            "'flexair.sim', 'flexair.experiments', 'mujoco', 'sectionproperties'))), "
            "file=sys.stderr)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stderr.strip().splitlines()[-1] == "['flexair.commands.common', " \
        "'flexair.commands.model']"


def test_help_lists_every_command_without_importing_them(capsys):
    code = ("import sys\nfrom flexair.cli import main\ntry:\n    main(['--help'])\n"
            "except SystemExit:\n    pass\n"
            "print([m for m in sys.modules if m.startswith('flexair.commands.')], file=sys.stderr)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stderr.strip() == "[]"
    assert all(name in out.stdout for name in COMMANDS)
