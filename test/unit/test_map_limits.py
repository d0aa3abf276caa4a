"""Map files the loader must refuse with a MapFormatError naming the file and the field: too big (from the
header, before the pixels are read), a NaN/inf origin, a negate other than 0/1, a P2 pixel that is no number."""
import tracemalloc

import numpy as np
import pytest

from quad_control.mapping.occupancy import DEFAULT_MAX_CELLS, MapFormatError, load_map, read_pgm

YAML = 'image: {image}\nresolution: 0.1\norigin: {origin}\nnegate: {negate}\noccupied_thresh: 0.65\n' \
       'free_thresh: 0.196\n'


def write_map(folder, pgm_bytes, origin='[0, 0, 0]', negate='0', name='m'):
    (folder / f'{name}.pgm').write_bytes(pgm_bytes)
    path = folder / f'{name}.yaml'
    path.write_text(YAML.format(image=f'{name}.pgm', origin=origin, negate=negate))
    return str(path)


def small_p5():
    return b'P5\n3 2\n255\n' + bytes([0, 254, 205, 254, 0, 254])


def test_a_20000_square_image_is_refused_from_its_header_without_allocating(tmp_path):
    # The header claims 20000 x 20000 pixels; the file holds 1 MB of them (a real one holds 400 MB).
    pgm = tmp_path / 'huge.pgm'
    pgm.write_bytes(b'P5\n20000 20000\n255\n' + bytes(1 << 20))
    (tmp_path / 'huge.yaml').write_text(YAML.format(image='huge.pgm', origin='[0, 0, 0]', negate=0))
    tracemalloc.start()
    with pytest.raises(MapFormatError) as err:
        load_map(str(tmp_path / 'huge.yaml'))
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    message = str(err.value)
    assert 'huge.pgm' in message and '20000 x 20000' in message and 'max_cells' in message
    assert peak < 200_000  # the header is read (64 kB at most), never the pixels


def test_the_limit_is_a_parameter(tmp_path):
    path = write_map(tmp_path, small_p5())
    assert load_map(path, max_cells=6).data.shape == (2, 3)
    with pytest.raises(MapFormatError, match='6 cells exceeds the limit of 5'):
        load_map(path, max_cells=5)
    assert DEFAULT_MAX_CELLS >= 201 * 201


@pytest.mark.parametrize('origin', ['[.nan, 0, 0]', '[0, .inf, 0]', '[0, 0, -.inf]'])
def test_non_finite_origin_is_refused(tmp_path, origin):
    with pytest.raises(MapFormatError, match=r'm\.yaml: field origin must be finite'):
        load_map(write_map(tmp_path, small_p5(), origin=origin))


@pytest.mark.parametrize('negate', ['7', '-1', 'true', 'yes'])
def test_negate_other_than_0_or_1_is_refused(tmp_path, negate):
    with pytest.raises(MapFormatError, match=r'm\.yaml: field negate must be 0 or 1'):
        load_map(write_map(tmp_path, small_p5(), negate=negate))


def test_negate_1_inverts(tmp_path):
    plain = load_map(write_map(tmp_path, small_p5(), name='a')).data
    inverted = load_map(write_map(tmp_path, small_p5(), negate='1', name='b')).data
    assert np.array_equal(plain == 100, inverted == 0) and np.all(inverted[plain == 0] == 100)


def test_non_numeric_p2_pixel_is_a_format_error(tmp_path):
    path = tmp_path / 'a.pgm'
    path.write_bytes(b'P2\n3 1\n255\n0 12x 254\n')
    with pytest.raises(MapFormatError, match=r"a\.pgm: P2 pixel '12x' is not a number"):
        read_pgm(str(path))


def test_p2_pixel_above_maxval_is_a_format_error(tmp_path):
    path = tmp_path / 'a.pgm'
    path.write_bytes(b'P2\n2 1\n15\n3 16\n')
    with pytest.raises(MapFormatError, match='exceeds maxval 15'):
        read_pgm(str(path))


def test_p2_and_p5_with_comments_read_the_same(tmp_path):
    (tmp_path / 'a.pgm').write_bytes(b'P2\n# a comment\n3 2\n# another\n255\n0 254 205\n254 0 254\n')
    (tmp_path / 'b.pgm').write_bytes(small_p5())
    assert np.array_equal(read_pgm(str(tmp_path / 'a.pgm')), read_pgm(str(tmp_path / 'b.pgm')))


def test_truncated_p5_body_is_refused(tmp_path):
    (tmp_path / 'a.pgm').write_bytes(b'P5\n3 2\n255\n' + bytes(5))
    with pytest.raises(MapFormatError, match='shorter than 3 x 2'):
        read_pgm(str(tmp_path / 'a.pgm'))
