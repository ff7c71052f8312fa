"""The names of this suite's filters, written once for the whole package: the pymeshlab name of
each filter (``ms.apply_filter(name)``, ``ms.<name>()``) and its MeshLab menu text, which ``.mlx``
filter scripts store as the filter's ``name``. The plugin defines both (filters/plugin); a test
checks that these are the plugin's."""

from __future__ import annotations

STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"
STAGE2 = "compute_selection_raw_feature_regions"
STAGE3 = "compute_selection_smooth_feature_regions"
STAGE4 = "generate_feature_curves_by_skeleton"
ALL_STAGES = "compute_feature_regions_and_curves"

#: The four stage filters in pipeline order.
STAGE_FILTERS = (STAGE1, STAGE2, STAGE3, STAGE4)
#: Every filter the plugin registers, in pipeline order (the all-stages filter last).
FILTERS = (*STAGE_FILTERS, ALL_STAGES)

#: pymeshlab name -> MeshLab menu text.
MENU_TEXT = {
    STAGE1: "Feature Regions 1: Feature Weights by Hinge Angle",
    STAGE2: "Feature Regions 2: Raw Feature Regions (Level-Set Active Contour)",
    STAGE3: "Feature Regions 3: Smooth Feature Regions (Boundary Active Contour)",
    STAGE4: "Feature Regions 4: Feature Curves by Skeleton",
    ALL_STAGES: "Feature Regions: All Stages, Convex and Concave",
}
#: MeshLab menu text -> pymeshlab name.
FILTER_OF_MENU_TEXT = {text: name for name, text in MENU_TEXT.items()}

#: The stages in order: the key of each in :attr:`FeatureResult.timings` and its filter.
STAGES = (("weights", STAGE1), ("raw_regions", STAGE2), ("smooth_regions", STAGE3), ("curves", STAGE4))


#: The feature kinds and stage 1's ``feature_kind`` value for each.
KINDS = ("convex", "concave")


KIND_CODES = {"convex": 0, "concave": 1}


#: What stage 4 calls the curves of each kind.
CURVE_NAMES = {"convex": "ridges", "concave": "ravines"}
