"""Every type of ROSPlan master's rosplan_dispatch_msgs and rosplan_knowledge_msgs (RDDL services
left out) exists here and hashes exactly like upstream's, or upstream nodes cannot talk to ours.

Each type lives in master's package of the same name (upstream/rosplan_dispatch_msgs,
upstream/rosplan_knowledge_msgs), so it travels as rosplan_dispatch_msgs/ActionDispatch, not under
this project's name. Two checks per type: the md5sum genmsg computes from the definition files
(msg/, srv/; action/ through the generated action messages) and the md5sum of the generated
Python class that rospy puts on the wire.
"""
import importlib
import os

import genmsg
import genmsg.msg_loader
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DISPATCH, KNOWLEDGE = "rosplan_dispatch_msgs", "rosplan_knowledge_msgs"
# master's split of the types between its two packages; the rest are rosplan_knowledge_msgs'
DISPATCH_TYPES = {
    "ActionDispatch", "ActionFeedback", "CompletePlan", "EsterelPlan", "EsterelPlanEdge", "EsterelPlanNode",
    "DispatchService", "GetPlanningParams", "ParsingService", "PlanningService", "ProblemService",
}

# master's md5sums, computed with genpy from upstream's definitions: (kind, name) -> md5
UPSTREAM_MD5 = {
    ("msg", "ActionDispatch"): "9d0c5c1ebcb48d5f31ecc568f41bc70b",
    ("msg", "ActionFeedback"): "6efa68a42d1d10ddf52cc6b649317f64",
    ("msg", "CompletePlan"): "18e478092c6dc720696935108af2bf4d",
    ("msg", "DomainAssignment"): "608e2cda022aeb305ce8f279edb74325",
    ("msg", "DomainFormula"): "b9c7cfc3aa64764d3a82f96d3671bab1",
    ("msg", "DomainInequality"): "f37701458d82c14a53dcc25df39cacaa",
    ("msg", "DomainOperator"): "169396bd4c8278ca06550ef5a062c243",
    ("msg", "EsterelPlan"): "1e103f349c0e055ed599b6701e869ea7",
    ("msg", "EsterelPlanEdge"): "1d2c55d97ec5947580a42b9057d254ce",
    ("msg", "EsterelPlanNode"): "56c4d424c0ed136cc9c74dbcf89f9977",
    ("msg", "ExprBase"): "5d33d1b51272864ef936be512369146f",
    ("msg", "ExprComposite"): "9633231342c31ed233d306d6bf5cb1d3",
    ("msg", "KnowledgeItem"): "eb1f72eba0c2c67ff10276f88d435a64",
    ("msg", "NonBlockingDispatchAction"): "2b19b905d937c7f85dffd06ae1609586",
    ("msg", "NonBlockingDispatchActionFeedback"): "921db2a2208639b9e4023cde00df0f98",
    ("msg", "NonBlockingDispatchActionGoal"): "a60dfc14b207ac75b14e883f79f64a44",
    ("msg", "NonBlockingDispatchActionResult"): "28adc64a33bb912694894eb99f48ad5b",
    ("msg", "NonBlockingDispatchFeedback"): "b0e54af8f023d5f87ea17158522ba89a",
    ("msg", "NonBlockingDispatchGoal"): "e470da16a00a40cddd225949002a7485",
    ("msg", "NonBlockingDispatchResult"): "7e14a3412cb82ba736fcf0fad2853ed3",
    ("msg", "PlanAction"): "d66266e3421d67a76aefe7a42bc8853a",
    ("msg", "PlanActionFeedback"): "f06ec5fbcc6a7668724052a6ea109f75",
    ("msg", "PlanActionGoal"): "021acace174dad0740f723d15cd7717f",
    ("msg", "PlanActionResult"): "76b9f4272133e5928a8d54e9ce17a32a",
    ("msg", "PlanFeedback"): "791f3441963c8bf65c82e3e2bc873576",
    ("msg", "PlanGoal"): "ec56e034bdab5d47c02286cf335fd906",
    ("msg", "PlanResult"): "313411de2c1c77ce96678865cae2f3a7",
    ("msg", "ProbabilisticEffect"): "38057e6bf125b030ee96bd190e741d81",
    ("msg", "StatusUpdate"): "184cadf1052e240c262af1a764339990",
    ("srv", "DispatchService"): "7e14a3412cb82ba736fcf0fad2853ed3",
    ("srv", "GenerateProblemService"): "691992df67730037ceca53e2831f2e82",
    ("srv", "GetAttributeService"): "3cc82ef324f36bd679ecec445033047e",
    ("srv", "GetDomainAttributeService"): "900aa034059a0ceeaa146f6ab4b7e066",
    ("srv", "GetDomainNameService"): "60174b39a7780212f0384c8d050df5a0",
    ("srv", "GetDomainOperatorDetailsService"): "ea304d01d151ad19fdb0e9adb942df1a",
    ("srv", "GetDomainOperatorService"): "01315931b687093b9f4ca53107f02d57",
    ("srv", "GetDomainPredicateDetailsService"): "a802ceff5ba44f69f622d31862a51d40",
    ("srv", "GetDomainTypeService"): "8cb6e21c43cdf2ec143646b3aeb9fd3d",
    ("srv", "GetEnumerableTypeService"): "620e0db27dedf37a3e89c5aaa3324d1b",
    ("srv", "GetInstanceService"): "72fcbb7309926c5129a3fae2ecc031b8",
    ("srv", "GetMetricService"): "2a717b6a70afe64acb5dfd82f017c6e7",
    ("srv", "GetPlanningParams"): "b809da7a1aeeaa475218aad83ae1b3c4",
    ("srv", "KnowledgeQueryService"): "91db8a76313a655a28845a16ca034c12",
    ("srv", "KnowledgeUpdateService"): "d060e04949a9983be27b1c491c4edf7c",
    ("srv", "KnowledgeUpdateServiceArray"): "87adfe9fbf9cea1700562caba17464f6",
    ("srv", "ParsingService"): "30a7fd003c9a74d70dc3c96bf0a9476f",
    ("srv", "PlanningService"): "b620a1e7a07d465aa5a10fe0ee615756",
    ("srv", "ProblemService"): "61fb3e0dd88c35b2c75cf0b688f40ee8",
    ("srv", "SetFloat"): "47e426851263ec40954663841ebdb36b",
    ("srv", "SetInt"): "bc437afb45673379bdb9f299f9cbbc9e",
    ("srv", "SetNamedBool"): "c7f243f8c6655aded1b4e1f571c7cee3",
}
# action/<name>.action generates <name>{Action,ActionGoal,ActionResult,ActionFeedback,Goal,Result,Feedback}
ACTIONS = ("NonBlockingDispatch", "Plan")


def package_of(name):
    """Master's package of a type (a generated action message goes with its action)."""
    base = next((a for a in ACTIONS if name.startswith(a)), name)
    return DISPATCH if base in DISPATCH_TYPES or base in ACTIONS else KNOWLEDGE


def _pkg_dir(pkg):
    return os.path.join(ROOT, "upstream", pkg)


def _search_path():
    import rospkg
    rp = rospkg.RosPack()
    path = {pkg: [os.path.join(_pkg_dir(pkg), "msg")] for pkg in (DISPATCH, KNOWLEDGE)}
    for dep in ("std_msgs", "diagnostic_msgs", "geometry_msgs", "actionlib_msgs"):
        path[dep] = [os.path.join(rp.get_path(dep), "msg")]
    return path


def _from_source(kind, name):
    """md5sum computed by genmsg from msg/ or srv/, or None for a generated action message."""
    context = genmsg.MsgContext.create_default()
    search_path = _search_path()
    pkg = package_of(name)
    if kind == "msg":
        path = os.path.join(_pkg_dir(pkg), "msg", name + ".msg")
        if not os.path.exists(path):
            return None
        spec = genmsg.msg_loader.load_msg_from_file(context, path, "%s/%s" % (pkg, name))
        genmsg.msg_loader.load_depends(context, spec, search_path)
    else:
        path = os.path.join(_pkg_dir(pkg), "srv", name + ".srv")
        spec = genmsg.msg_loader.load_srv_from_file(context, path, "%s/%s" % (pkg, name))
        genmsg.msg_loader.load_depends(context, spec.request, search_path)
        genmsg.msg_loader.load_depends(context, spec.response, search_path)
    return genmsg.compute_md5(context, spec)


@pytest.mark.parametrize("kind,name", sorted(UPSTREAM_MD5))
def test_generated_class_hashes_as_upstream(kind, name):
    module = importlib.import_module("%s.%s" % (package_of(name), kind))
    cls = getattr(module, name)
    assert cls._md5sum == UPSTREAM_MD5[(kind, name)], "%s/%s hashes as %s, master as %s" % (
        kind, name, cls._md5sum, UPSTREAM_MD5[(kind, name)])
    # the name on the wire (rostopic type, a connection header's type) is master's
    assert cls._type == "%s/%s" % (package_of(name), name)


@pytest.mark.parametrize("kind,name", sorted(UPSTREAM_MD5))
def test_definition_file_hashes_as_upstream(kind, name):
    md5 = _from_source(kind, name)
    if md5 is None:
        base = next(a for a in ACTIONS if name.startswith(a))
        assert os.path.exists(os.path.join(_pkg_dir(DISPATCH), "action", base + ".action"))
        pytest.skip("generated from action/%s.action: checked through its generated class" % base)
    assert md5 == UPSTREAM_MD5[(kind, name)], "%s/%s hashes as %s, master as %s" % (
        kind, name, md5, UPSTREAM_MD5[(kind, name)])


def test_every_master_type_is_listed():
    """Master's two packages hold 29 messages (14 generated from 2 actions) and 22 services
    besides the RDDL ones."""
    kinds = [kind for kind, _ in UPSTREAM_MD5]
    assert (kinds.count("msg"), kinds.count("srv")) == (29, 22)
    generated = {a + suffix for a in ACTIONS for suffix in (
        "Action", "ActionGoal", "ActionResult", "ActionFeedback", "Goal", "Result", "Feedback")}
    assert generated <= {name for kind, name in UPSTREAM_MD5 if kind == "msg"}


def test_the_types_live_only_in_upstream_packages():
    """Every definition file under upstream/ is one of master's types, and rosplan_multirobot's own
    msg/ and srv/ hold none of them (a copy there would travel under the project's name)."""
    for pkg in (DISPATCH, KNOWLEDGE):
        for kind, ext in (("msg", ".msg"), ("srv", ".srv")):
            for f in os.listdir(os.path.join(_pkg_dir(pkg), kind)):
                name = f[: -len(ext)]
                assert (kind, name) in UPSTREAM_MD5 and package_of(name) == pkg, "%s/%s/%s" % (pkg, kind, f)
    own = {f.rsplit(".", 1)[0] for kind in ("msg", "srv") for f in os.listdir(os.path.join(ROOT, kind))}
    assert not own & {name for _, name in UPSTREAM_MD5}, "upstream types in msg/ or srv/: %s" % sorted(
        own & {name for _, name in UPSTREAM_MD5})
