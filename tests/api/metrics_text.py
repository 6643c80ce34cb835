"""Reading GET /api/v1/metrics with prometheus_client's text parser. Samples are looked up by the
names the server uses today; a count exported as a Prometheus counter, its sample name ending in
`_total` (as with prometheus-cpp), is found under the same name."""
from prometheus_client.parser import text_string_to_metric_families


def parse_metrics(text: str) -> list:
    """The metric families of a metrics text. Fails on a line that is not Prometheus text, on a
    family without its # TYPE line, and on a sample with a timestamp (or any stray token)."""
    families = list(text_string_to_metric_families(text))
    for family in families:
        assert family.type != "unknown", f"{family.name} has no # TYPE line"
        assert all(s.timestamp is None for s in family.samples), f"{family.name}: a sample with a timestamp"
    return families


def metric(families: list, name: str, **labels: str) -> float:
    """The value of the one sample `name` (or counter-typed `name`_total) with exactly these labels."""
    names = {name} if name.endswith("_total") else {name, name + "_total"}
    found = [s.value for f in families for s in f.samples if s.name in names and s.labels == labels]
    assert len(found) == 1, f"{name}{labels}: {len(found)} samples"
    return found[0]


def metric_type(families: list, name: str) -> str:
    """The declared type of the family `name` (a counter's name without its `_total`)."""
    types = {f.name: f.type for f in families}
    assert name in types, f"no metric family {name}"
    return types[name]
