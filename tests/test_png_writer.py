"""workflows.png_writer: pictures written on a second thread are the same files, read back as the same pixels.

validate's images and animations steps encode each PNG and GIF on a writer thread while the next picture is
drawn; a read-back inside the block must see its whole file, and must get exactly the pixels matplotlib's PNG
reader would decode from it (the image checks count colours: one level off would move a sign).
"""
import threading

import numpy as np
import pytest

from diskxval.workflows import image_pixels
from diskxval.workflows.png_writer import background_writes, write_later, write_png, written


def _picture(seed: int) -> np.ndarray:
    return (np.random.default_rng(seed).random((40, 56, 3)) * 255).astype(np.uint8)


def test_background_files_are_the_bytes_of_direct_ones(tmp_path):
    direct = [write_png(tmp_path / f"direct_{k}.png", _picture(k), level) for k, level in ((0, None), (1, 1))]
    with background_writes():
        later = [write_png(tmp_path / f"later_{k}.png", _picture(k), level) for k, level in ((0, None), (1, 1))]
    assert [p.read_bytes() for p in direct] == [p.read_bytes() for p in later]


def test_a_read_back_waits_for_its_file_and_gets_the_decoders_pixels(tmp_path):
    gate = threading.Event()

    def slow_write(path, img):
        gate.wait(5.0)   # the writer is still busy when the read-back asks
        write_png(path, img)
    img = _picture(3)
    with background_writes():
        write_later(tmp_path / "a.png", slow_write, img)
        assert not (tmp_path / "a.png").exists()
        threading.Timer(0.05, gate.set).start()
        kept = image_pixels.read_png(tmp_path / "a.png")     # waits, then the writer's pixels, not decoded
    decoded = image_pixels._decode_png(tmp_path / "a.png")
    assert kept.dtype == decoded.dtype and np.array_equal(kept, decoded)
    assert np.array_equal(np.round(kept * 255).astype(np.uint8), img)


def test_a_failed_write_is_raised_where_it_is_waited_for(tmp_path):
    def broken(path, *_):
        raise OSError(f"disk full: {path.name}")
    with pytest.raises(OSError, match="disk full: b.png"):
        with background_writes():
            write_later(tmp_path / "b.png", broken)
    with background_writes():
        write_later(tmp_path / "c.png", broken)
        with pytest.raises(OSError, match="disk full: c.png"):
            written(tmp_path / "c.png")


def test_a_picture_still_queued_is_read_back_from_its_pixels_without_waiting(tmp_path):
    gate = threading.Event()
    img = _picture(4)
    with background_writes():
        write_later(tmp_path / "busy.png", lambda path: gate.wait(5.0))   # holds the writer thread
        write_png(tmp_path / "a.png", img, 1)
        early = image_pixels.read_png(tmp_path / "a.png")                  # not written yet: no file to wait for
        assert not (tmp_path / "a.png").exists()
        gate.set()
    assert np.array_equal(early, image_pixels._decode_png(tmp_path / "a.png"))


def test_the_same_path_written_again_in_a_block_reads_back_the_new_picture(tmp_path):
    with background_writes():
        for seed in range(6):   # each write's pixels, never an earlier picture of the same file
            img = _picture(10 + seed)
            write_png(tmp_path / "again.png", img, 1)
            assert np.array_equal(image_pixels.read_png(tmp_path / "again.png"),
                                  image_pixels.decoded_pixels(img))
    assert np.array_equal(image_pixels._decode_png(tmp_path / "again.png"), image_pixels.decoded_pixels(img))
