import subprocess
import sys

from milabot import __version__
from milabot.cli import main


def test_version(capsys):
    try:
        main(["--version"])
    except SystemExit as done:
        assert done.code == 0
    assert __version__ in capsys.readouterr().out


def test_help_lists_the_commands(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "usage: milabot" in out


def test_console_command_runs():
    proc = subprocess.run([sys.executable, "-m", "milabot.cli", "--help"], capture_output=True, text=True)
    assert proc.returncode == 0
    assert "MILAbot" in proc.stdout
