"""nearest_rank: the one percentile rule of the latency line, the order figures and the benches."""
import pytest

from rosplan_multirobot.stats import nearest_rank


def test_p95_of_twenty_values_is_the_nineteenth_smallest_in_any_order():
    values = [float(v) for v in range(20, 0, -1)]       # 20 .. 1, unsorted on purpose
    assert nearest_rank(values, 0.95) == 19.0
    assert values[0] == 20.0                            # the caller's list is not sorted in place


def test_p95_of_few_values_is_the_largest_and_one_value_is_every_percentile():
    assert nearest_rank([0.2, 0.1, 0.3], 0.95) == 0.3
    assert nearest_rank([4.5], 0.95) == 4.5 and nearest_rank([4.5], 0.01) == 4.5


def test_median_by_nearest_rank_takes_the_lower_middle_of_an_even_count():
    assert nearest_rank([1.0, 2.0, 3.0, 4.0], 0.5) == 2.0


@pytest.mark.parametrize("values, share, words", [
    ([], 0.95, "no values"), ([1.0], 0.0, "outside (0, 1]"), ([1.0], 95.0, "outside (0, 1]")])
def test_no_values_or_a_share_outside_0_1_is_refused(values, share, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
        nearest_rank(values, share)
