"""Where output goes (issue 11, class 1 and the rollback of class 9): a regular file is replaced
atomically, a link is followed and kept, a device or a FIFO with a reader is written through and
never replaced, anything else is refused; an interrupt between the renames of a two-file output
puts the old files back; a name as long as the file system allows still writes."""

from __future__ import annotations

import os
import stat

import pytest

from conftest import SPECS

SPEC = SPECS / "spring_mass.yaml"


def test_dev_null_stays_a_device(run_cli):
    status, _, err = run_cli("derive", SPEC, "--output", "/dev/null")
    assert status == 0, err
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_link_is_followed_and_kept(run_cli, tmp_path):
    target = tmp_path / "real.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    status, _, err = run_cli("derive", SPEC, "--output", link)
    assert status == 0, err
    assert link.is_symlink() and "spring_mass" in target.read_text()
    device_link = tmp_path / "null"
    device_link.symlink_to("/dev/null")
    status, _, err = run_cli("derive", SPEC, "--output", device_link)
    assert status == 0, err
    assert device_link.is_symlink() and stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_fifo_with_a_reader_is_written_through(run_cli, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # the text is smaller than the pipe's buffer
    try:
        status, _, err = run_cli("derive", SPEC, "--output", fifo)
        assert status == 0, err
        assert b"spring_mass" in os.read(reader, 1 << 16)
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_fifo_nobody_reads_is_refused_not_replaced(run_cli, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    status, _, err = run_cli("derive", SPEC, "--output", fifo)
    assert status == 2 and "FIFO nobody reads" in err
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_socket_is_refused(run_cli, tmp_path):
    import socket
    path = tmp_path / "s"
    server = socket.socket(socket.AF_UNIX)
    server.bind(str(path))
    try:
        status, _, err = run_cli("derive", SPEC, "--output", path)
        assert status == 2 and "socket" in err
        assert stat.S_ISSOCK(os.stat(path).st_mode)
    finally:
        server.close()


def test_an_interrupt_between_the_renames_restores_both_files(run_cli, tmp_path, monkeypatch):
    for name in ("spring_mass.h", "spring_mass.c"):
        (tmp_path / name).write_text(f"old {name}")
    real_replace = os.replace
    calls = []

    def interrupted(source, target):
        calls.append(target)
        if len(calls) == 2:  # the first file is in place, the second not yet
            raise KeyboardInterrupt
        real_replace(source, target)

    monkeypatch.setattr(os, "replace", interrupted)
    status, _, _ = run_cli("derive", SPEC, "--format", "c", "--output", tmp_path)
    monkeypatch.setattr(os, "replace", real_replace)
    assert status == 130
    assert (tmp_path / "spring_mass.h").read_text() == "old spring_mass.h"
    assert (tmp_path / "spring_mass.c").read_text() == "old spring_mass.c"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spring_mass.c", "spring_mass.h"]


def test_a_name_as_long_as_the_file_system_allows(write_spec, run_cli, tmp_path):
    name = "s" * 240  # NAME.py is 243 characters: a temporary named after it would not fit
    path = write_spec(SPEC.read_text().replace("name: spring_mass", f"name: {name}"))
    out = tmp_path / "out"
    for format in ("python", "c"):
        status, _, err = run_cli("derive", path, "--format", format, "--output", f"{out}/")
        assert status == 0, err
    assert sorted(p.suffix for p in out.iterdir()) == [".c", ".h", ".py"]


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to make a block device")
def test_a_block_device_is_refused(run_cli, tmp_path):
    device = tmp_path / "block"
    os.mknod(device, stat.S_IFBLK | 0o600, os.makedev(7, 200))  # a loop device number; never opened
    status, _, err = run_cli("derive", SPEC, "--output", device)
    assert status == 2 and "block device" in err
    assert stat.S_ISBLK(os.stat(device).st_mode)
