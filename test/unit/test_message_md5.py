"""The ROSPlan-compatible types must hash exactly like upstream's, or upstream nodes cannot talk to ours."""
import os

import genmsg
import genmsg.msg_loader
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PKG = "rosplan_multirobot"

# computed with genmsg from upstream ROSPlan's definitions (see ../shared/reference/rosplan-interfaces.md)
UPSTREAM_MD5 = {
    "ActionDispatch": "9d0c5c1ebcb48d5f31ecc568f41bc70b",
    "ActionFeedback": "6efa68a42d1d10ddf52cc6b649317f64",
    "CompletePlan": "18e478092c6dc720696935108af2bf4d",
    "EsterelPlan": "1e103f349c0e055ed599b6701e869ea7",
    "KnowledgeItem": "eb1f72eba0c2c67ff10276f88d435a64",
    "DomainFormula": "b9c7cfc3aa64764d3a82f96d3671bab1",
    "DomainOperator": "169396bd4c8278ca06550ef5a062c243",
    "KnowledgeUpdateService": "d060e04949a9983be27b1c491c4edf7c",
    "KnowledgeQueryService": "91db8a76313a655a28845a16ca034c12",
    "DispatchService": "7e14a3412cb82ba736fcf0fad2853ed3",
    "PlanningService": "b620a1e7a07d465aa5a10fe0ee615756",
}


def _search_path():
    import rospkg
    rp = rospkg.RosPack()
    path = {PKG: [os.path.join(ROOT, "msg")]}
    for dep in ("std_msgs", "diagnostic_msgs", "geometry_msgs"):
        path[dep] = [os.path.join(rp.get_path(dep), "msg")]
    return path


@pytest.fixture(scope="module")
def context():
    ctx = genmsg.MsgContext.create_default()
    return ctx


@pytest.mark.parametrize("name", sorted(UPSTREAM_MD5))
def test_md5_matches_upstream(context, name):
    search_path = _search_path()
    msg_file = os.path.join(ROOT, "msg", name + ".msg")
    if os.path.exists(msg_file):
        spec = genmsg.msg_loader.load_msg_from_file(context, msg_file, "%s/%s" % (PKG, name))
        genmsg.msg_loader.load_depends(context, spec, search_path)
        md5 = genmsg.compute_md5(context, spec)
    else:
        srv_file = os.path.join(ROOT, "srv", name + ".srv")
        spec = genmsg.msg_loader.load_srv_from_file(context, srv_file, "%s/%s" % (PKG, name))
        genmsg.msg_loader.load_depends(context, spec.request, search_path)
        genmsg.msg_loader.load_depends(context, spec.response, search_path)
        md5 = genmsg.compute_md5(context, spec)
    assert md5 == UPSTREAM_MD5[name], "%s hashes as %s, upstream is %s" % (name, md5, UPSTREAM_MD5[name])


def test_all_eleven_upstream_types_checked():
    assert len(UPSTREAM_MD5) == 11
