import pytest

from beclone.fsutil import PendingFile, file_sha256, replace_dir, staged_dir, write_atomic


def test_replace_dir_puts_the_new_folder_in_place_of_the_old_and_leaves_nothing_behind(tmp_path):
    out = tmp_path / "data"
    first = tmp_path / ".data.tmp1"
    first.mkdir()
    write_atomic(first / "a.txt", "one")
    replace_dir(first, out)
    assert (out / "a.txt").read_text() == "one" and not first.exists()

    second = tmp_path / ".data.tmp2"
    second.mkdir()
    write_atomic(second / "b.txt", "two")
    replace_dir(second, out)
    assert sorted(p.name for p in out.iterdir()) == ["b.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data"]


def test_write_atomic_leaves_no_temporary_file_when_the_write_fails(tmp_path):
    target = tmp_path / "x.json"
    write_atomic(target, "old")
    with pytest.raises(TypeError):
        write_atomic(target, object())  # reaches the write, which refuses it
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


def test_staged_dir_replaces_the_folder_only_when_the_block_finishes(tmp_path):
    out = tmp_path / "runs" / "demos"
    with staged_dir(out) as tmp:
        write_atomic(tmp / "manifest.json", "{}")
        assert not out.exists()
    assert [p.name for p in out.iterdir()] == ["manifest.json"]

    with pytest.raises(RuntimeError), staged_dir(out) as tmp:
        write_atomic(tmp / "half.json", "{")
        raise RuntimeError("stopped half-way")
    assert [p.name for p in out.iterdir()] == ["manifest.json"]
    assert [p.name for p in out.parent.iterdir()] == ["demos"]


def test_a_pending_file_appears_only_when_committed(tmp_path):
    target = tmp_path / "trace.jsonl"
    target.write_bytes(b"old")
    pending = PendingFile(target)
    pending.file.write(b"new, ")
    pending.file.write(b"line by line")
    assert target.read_bytes() == b"old"  # nothing changes before the commit
    pending.commit()
    pending.commit()  # once
    assert target.read_bytes() == b"new, line by line"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trace.jsonl"]
    dropped = PendingFile(target)
    dropped.file.write(b"half")
    dropped.abort()
    assert target.read_bytes() == b"new, line by line"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trace.jsonl"]


def test_file_sha256_is_the_digest_of_the_bytes_read_in_blocks(tmp_path):
    import hashlib

    data = bytes(range(256)) * 5000  # more than one block of 1 MiB
    path = tmp_path / "blob.bin"
    path.write_bytes(data)
    assert file_sha256(path) == hashlib.sha256(data).hexdigest()
    assert file_sha256(str(path)) == file_sha256(path)
    (tmp_path / "empty").write_bytes(b"")
    assert file_sha256(tmp_path / "empty") == hashlib.sha256(b"").hexdigest()
