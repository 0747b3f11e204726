"""
gco core (C++): kinematics, learning, collision and planning
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AlignedSet', 'AlignmentReference', 'Collision', 'CriticalOrientations', 'CriticalPolicy', 'Demonstration', 'DemonstrationRecord', 'GeneralizedCylinder', 'IkOptions', 'IkResult', 'IkStatus', 'Method', 'OrientedBox', 'Passage', 'PathIkResult', 'Plan', 'PlanStatus', 'Planner', 'PlannerOptions', 'PreprocessOptions', 'PreprocessReport', 'Preprocessed', 'Reproduction', 'Robot', 'Scene', 'Smoothed', 'Spread', 'StageTimes', 'StartCase', 'StartCheck', 'SweepReport', 'Trajectory', 'TransferOptions', 'TransferResult', 'TransferStatus', 'TubeCollision', 'TubeReport', 'WorksiteDescription', 'WorksiteFeed', 'WorksiteLimits', 'WorksiteObstacle', 'WorksiteTolerance', 'WorksiteTool', 'align', 'average_quaternion', 'bundle_csv_cell', 'bundle_csv_files', 'check_demonstration_rows', 'check_rates', 'component_half_diagonal', 'connect_start', 'critical_orientations', 'default_assets_dir', 'dtw', 'fixed_transform', 'insertion_point', 'intersection_volume', 'load_demonstration_csv', 'load_demonstration_files', 'load_worksite', 'minimum_roll', 'opening_passage', 'orientation_profile', 'parse_demonstration_csv', 'parse_worksite', 'passage_height', 'place_keys', 'plan_transfer', 'preprocess', 'rdp_keypoints', 'remove_idle', 'reproduce', 'resample', 'slice_fits', 'slice_width', 'smooth', 'time_parameterize', 'timed_trajectory', 'translate_to_target', 'volumetric_difference', 'volumetric_threshold']
class Demonstration:
    """
    A demonstration: timed tool poses in the world frame.
    
    Parameters
    ----------
    time : (N,) array, seconds, strictly increasing
    positions : (N, 3) array, metres
    orientations : (N, 4) array of unit quaternions (x, y, z, w)
    
    Raises ValueError naming the problem (too few samples, non-finite value, non-unit quaternion,
    time not increasing).
    """
    def __getstate__(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 4]"]]:
        ...
    def __init__(self, time: typing.Any, positions: typing.Any, orientations: typing.Any) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def orientations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 4]"]:
        """
        (N, 4) quaternions (x, y, z, w)
        """
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (N, 3) metres
        """
    @property
    def time(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N,) seconds
        """
class IkOptions:
    """
    Options of Robot.inverse_kinematics and inverse_kinematics_path. Every field is a keyword of the
    constructor; the defaults are the C++ struct's (gco/robot.hpp), repr(IkOptions()) shows them.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def max_iterations(self) -> int:
        """
        per attempt (the warm start and each restart)
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_joint_step(self) -> float:
        """
        rad, path mode: larger joint steps are reported Discontinuity
        """
    @max_joint_step.setter
    def max_joint_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def orientation_tolerance(self) -> float:
        """
        rad, angle of R_target R(q)^T
        """
    @orientation_tolerance.setter
    def orientation_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def orientation_weight(self) -> float:
        """
        weight of the orientation rows; 0 = position-only (the paper's GC)
        """
    @orientation_weight.setter
    def orientation_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_tolerance(self) -> float:
        """
        m, |p_target - p(q)|
        """
    @position_tolerance.setter
    def position_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def restarts(self) -> int:
        """
        random restarts within limits after the warm start fails
        """
    @restarts.setter
    def restarts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rng_seed(self) -> int:
        """
        seeds the random restarts: results are reproducible
        """
    @rng_seed.setter
    def rng_seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class IkStatus:
    """
    Outcome of an inverse-kinematics solve; only Converged is usable.
    
    Members:
    
      Converged : within both tolerances and within limits
    
      MaxIterations : iterations and restarts used up
    
      JointLimits : not converged; best attempt pinned at a limit
    
      Unreachable : target beyond the arm's reach
    
      Discontinuity : path mode: converged but a joint jumped more than max_joint_step
    
      SolverError : KDL returned an error code
    """
    Converged: typing.ClassVar[IkStatus]
    Discontinuity: typing.ClassVar[IkStatus]
    JointLimits: typing.ClassVar[IkStatus]
    MaxIterations: typing.ClassVar[IkStatus]
    SolverError: typing.ClassVar[IkStatus]
    Unreachable: typing.ClassVar[IkStatus]
    __members__: typing.ClassVar[dict[str, IkStatus]]
    @typing.overload
    def __eq__(self, other: IkStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: IkStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class IkResult:
    """
    Result of one IK solve.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def ok(self) -> bool:
        """
        True when status is Converged.
        """
    @property
    def iterations(self) -> int:
        """
        over all attempts
        """
    @property
    def orientation_error(self) -> float:
        """
        rad
        """
    @property
    def position_error(self) -> float:
        """
        m
        """
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (dof,) joint values, always within limits
        """
    @property
    def status(self) -> IkStatus:
        """
        IkStatus
        """
class PathIkResult:
    """
    Result of a path IK solve, one row per waypoint.
    """
    def __bool__(self) -> bool:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def ok(self) -> bool:
        """
        True when every waypoint converged without a jump.
        """
    @property
    def converged(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        (N,) bool, status == Converged
        """
    @property
    def first_failure(self) -> int:
        """
        index of the first waypoint not Converged, -1 if none
        """
    @property
    def max_joint_step(self) -> float:
        """
        largest |dq_j| between consecutive waypoints, rad
        """
    @property
    def orientation_error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N,) rad
        """
    @property
    def position_error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N,) m
        """
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, dof) joint values
        """
    @property
    def status(self) -> list[IkStatus]:
        """
        list of IkStatus, per waypoint
        """
class Robot:
    """
    A serial arm read from a URDF (urdfdom), kinematics by KDL, IK by damped least squares.
    
    Poses are 7 numbers (x, y, z, qx, qy, qz, qw) in the WORLD frame: world_T_tool =
    base_pose * base_T_tool(q). Copies (copy.copy) share the model and have their own base pose.
    """
    @staticmethod
    def from_urdf_file(path: str, base_link: str = 'base_link', tip_link: str = 'tcp') -> Robot:
        """
        Load the chain base_link → tip_link from a URDF file.
        
        Raises
        ------
        ValueError
            missing file, malformed URDF, unknown link, tip not below base, no movable joints.
        """
    @staticmethod
    def from_urdf_string(xml: str, base_link: str = 'base_link', tip_link: str = 'tcp') -> Robot:
        """
        Load the chain base_link → tip_link from URDF text (errors as from_urdf_file).
        """
    def __copy__(self) -> Robot:
        ...
    def __deepcopy__(self, memo: dict) -> Robot:
        ...
    def __repr__(self) -> str:
        ...
    def collision_link_joints(self) -> list[int]:
        """
        Movable joints between base_link and each collision link; links whose counts differ by at most one are not checked against each other for self-collision.
        """
    def collision_links(self) -> list[str]:
        """
        Distinct link names of collision_shapes(), base to tip.
        """
    def collision_shapes(self) -> list:
        """
        Collision primitives of the chain's links (and links fixed to them, e.g. a tool).
        
        Returns
        -------
        list of dict with keys link (str), kind ("box", "cylinder", "sphere"), size ((3,): box edge
        lengths; cylinder (radius, length, 0) along local z; sphere (radius, 0, 0)) and origin ((7,) pose
        of the primitive in the link frame).
        """
    def forward_kinematics(self, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Tool pose(s) for joint values.
        
        Parameters
        ----------
        q : (dof,) or (N, dof) array
        
        Returns
        -------
        (7,) or (N, 7) array of poses (x, y, z, qx, qy, qz, qw)
        """
    def inverse_kinematics(self, target: typing.Any, seed: typing.Any = None, *, options: IkOptions | None = None, **kwargs) -> IkResult:
        """
        Joint values reaching the tool pose `target`, from `seed` (default: nominal_configuration()).
        
        Parameters
        ----------
        target : (7,) pose (x, y, z, qx, qy, qz, qw), unit quaternion
        seed : (dof,) warm start, clamped into the limits
        options : gco.IkOptions, optional (default IkOptions())
        **flat : deprecated aliases of the IkOptions fields (position_tolerance, ..., rng_seed)
        
        
        Returns
        -------
        IkResult; check result.ok() or result.status, never a silent wrong answer.
        """
    def inverse_kinematics_path(self, waypoints: typing.Any, seed: typing.Any = None, *, options: IkOptions | None = None, **kwargs) -> PathIkResult:
        """
        IK along a path: waypoint i is seeded from the solution of waypoint i-1 (the first from `seed`).
        
        Parameters
        ----------
        waypoints : (N, 7) poses
        seed : (dof,) joint values for the first waypoint (default: nominal_configuration())
        options : gco.IkOptions, optional (default IkOptions())
        **flat : deprecated aliases of the IkOptions fields (position_tolerance, ..., rng_seed)
        
        
        Returns
        -------
        PathIkResult with q (N, dof), status per waypoint, residuals, first_failure, max_joint_step.
        """
    def jacobian(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        The geometric Jacobian of the tool tip at q in the world frame, (6, dof): rows 0-2 the tip's
        linear velocity (m/s), rows 3-5 its angular velocity (rad/s), per unit joint rate.
        """
    def link_poses(self, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        (L, 7) world poses of collision_links() at joint values q (dof,).
        """
    def manipulability(self, q: typing.Any, length: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> float:
        """
        Yoshikawa's manipulability sqrt(det(J J^T)) of jacobian(q), its linear rows divided by
        `length` (m): with the arm's size (e.g. reach) it has no unit, so one threshold serves any
        arm. 0 at a singularity. ValueError for a length that is not finite and > 0.
        """
    def nominal_configuration(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The default IK seed, (dof,): the middle of each joint's limits (0 for continuous joints).
        """
    @property
    def base_link(self) -> str:
        """
        chain base link
        """
    @property
    def base_pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        world pose of the base link, 7 numbers (x, y, z, qx, qy, qz, qw)
        """
    @base_pose.setter
    def base_pose(self, arg1: typing.Any) -> None:
        ...
    @property
    def dof(self) -> int:
        """
        number of movable joints
        """
    @property
    def joint_names(self) -> list[str]:
        """
        movable joints, base to tip
        """
    @property
    def lower_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (dof,) rad (m if prismatic)
        """
    @property
    def name(self) -> str:
        """
        URDF robot name
        """
    @property
    def reach(self) -> float:
        """
        largest distance from the first joint the tip can reach, m
        """
    @property
    def tip_link(self) -> str:
        """
        chain tip link (the tool frame)
        """
    @property
    def upper_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (dof,) rad (m if prismatic)
        """
    @property
    def velocity_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (dof,) rad/s
        """
class Trajectory:
    """
    A timed joint trajectory (time, positions, velocities, accelerations), as a controller is sent it.
    """
    @property
    def accelerations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, dof) rad/s^2
        """
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, dof) rad
        """
    @property
    def time(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N,) s from the start
        """
    @property
    def velocities(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, dof) rad/s, zero at both ends
        """
class AlignedSet:
    """
    m demonstrations aligned to a common length n: row s of every member is the same phase.
    
    The input of the generalized cylinder and the planner. ``gco.preprocess`` makes one; it can
    also be built from arrays.
    
    Parameters
    ----------
    positions : (m, n, 3) array, metres
    orientations : (m, n, 4) array of unit quaternions (x, y, z, w)
    
    Raises ValueError on wrong shapes, mismatched m or n, non-finite values or non-unit
    quaternions (tolerance 1e-5; accepted ones are renormalised).
    """
    def __getstate__(self) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        ...
    def __init__(self, positions: typing.Any, orientations: typing.Any) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def demonstrations(self) -> int:
        """
        m
        """
    @property
    def orientations(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, n, 4) aligned unit quaternions (x, y, z, w) (a copy)
        """
    @property
    def positions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, n, 3) aligned positions, metres (a copy)
        """
    @property
    def samples(self) -> int:
        """
        n
        """
class AlignmentReference:
    """
    Which demonstration DTW aligns onto.
    
    Members:
    
      Medoid : the demo with the least total DTW cost to the others
    
      First : demonstration 0
    """
    First: typing.ClassVar[AlignmentReference]
    Medoid: typing.ClassVar[AlignmentReference]
    __members__: typing.ClassVar[dict[str, AlignmentReference]]
    @typing.overload
    def __eq__(self, other: AlignmentReference) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: AlignmentReference) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PreprocessOptions:
    """
    Options of ``gco.preprocess``. Every field is a keyword of the constructor; the defaults are
    the C++ struct's (gco/preprocessing.hpp), ``repr(PreprocessOptions())`` shows them.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def angle_scale(self) -> float:
        """
        metres of arc length per radian of rotation when resampling
        """
    @angle_scale.setter
    def angle_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def band(self) -> int:
        """
        Sakoe-Chiba band half-width in samples; < 0 for none
        """
    @band.setter
    def band(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def end_angle_tolerance(self) -> float:
        ...
    @end_angle_tolerance.setter
    def end_angle_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def end_tolerance(self) -> float:
        ...
    @end_tolerance.setter
    def end_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def eps_angle(self) -> float:
        """
        RDP orientation tolerance, rad
        """
    @eps_angle.setter
    def eps_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def eps_position(self) -> float:
        """
        RDP position tolerance, m
        """
    @eps_position.setter
    def eps_position(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def idle_angle(self) -> float:
        """
        ... nor orientation (rad) moved by more
        """
    @idle_angle.setter
    def idle_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def idle_position(self) -> float:
        """
        a sample is idle when neither position (m) ...
        """
    @idle_position.setter
    def idle_position(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_disagreement(self) -> float:
        ...
    @max_disagreement.setter
    def max_disagreement(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_demonstrations(self) -> int:
        ...
    @min_demonstrations.setter
    def min_demonstrations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_end_floor(self) -> float:
        ...
    @outlier_end_floor.setter
    def outlier_end_floor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_path_floor(self) -> float:
        ...
    @outlier_path_floor.setter
    def outlier_path_floor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_path_ratio(self) -> float:
        ...
    @outlier_path_ratio.setter
    def outlier_path_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_ratio(self) -> float:
        ...
    @outlier_ratio.setter
    def outlier_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_threshold(self) -> float:
        ...
    @outlier_threshold.setter
    def outlier_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reference(self) -> AlignmentReference:
        """
        AlignmentReference
        """
    @reference.setter
    def reference(self, arg0: AlignmentReference) -> None:
        ...
    @property
    def reject_outliers(self) -> bool:
        """
        drop demos that disagree with the consensus (kept >= min_demonstrations)
        """
    @reject_outliers.setter
    def reject_outliers(self, arg0: bool) -> None:
        ...
    @property
    def samples(self) -> int:
        """
        n, samples per aligned demonstration (the paper's 1,500)
        """
    @samples.setter
    def samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def smooth(self) -> bool:
        """
        smooth each demo (GCV strength)
        """
    @smooth.setter
    def smooth(self, arg0: bool) -> None:
        ...
    @property
    def smoothing_max_period(self) -> float:
        """
        s: cap of the smoother's half-gain period
        """
    @smoothing_max_period.setter
    def smoothing_max_period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def trusted(self) -> list[int]:
        """
        input indices never dropped as outliers (a corrective demonstration)
        """
    @trusted.setter
    def trusted(self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
class PreprocessReport:
    """
    What preprocess did, one entry per demonstration (input order).
    """
    def __repr__(self) -> str:
        ...
    @property
    def drop_reasons(self) -> list[str]:
        """
        why each was dropped
        """
    @property
    def dropped(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        input indices of the dropped demonstrations
        """
    @property
    def dtw_costs(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) DTW cost to the reference (0 for the reference)
        """
    @property
    def end_score(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) consensus final-pose distance, m
        """
    @property
    def eps_angle_used(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) RDP angle tolerance used
        """
    @property
    def eps_position_used(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) RDP position tolerance used (coarsened when noise would pin > n/2 key points)
        """
    @property
    def idle_removed(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (m,) samples removed as idle
        """
    @property
    def kept(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        input indices of the aligned demonstrations
        """
    @property
    def keypoints(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (m,) RDP key points kept (incl. first and last)
        """
    @property
    def noise_angle(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) rms angle removed by smoothing, rad
        """
    @property
    def noise_position(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) rms removed by smoothing, m (a noise estimate)
        """
    @property
    def path_score(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) consensus path distance, m
        """
    @property
    def raw_samples(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (m,) samples as recorded
        """
    @property
    def reference(self) -> int:
        """
        index (into the input) of the reference demonstration
        """
    @property
    def warnings(self) -> list[str]:
        """
        e.g. demos disagreeing at the seat
        """
class Preprocessed:
    """
    Result of gco.preprocess: aligned set + report.
    """
    def __repr__(self) -> str:
        ...
    @property
    def aligned(self) -> AlignedSet:
        """
        the gco.AlignedSet (m x n poses)
        """
    @property
    def orientations(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, n, 4) aligned quaternions (x, y, z, w)
        """
    @property
    def positions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, n, 3) aligned positions
        """
    @property
    def report(self) -> PreprocessReport:
        """
        gco.PreprocessReport
        """
class Smoothed:
    """
    Result of gco.smooth: the demo and the strengths chosen.
    """
    @property
    def demo(self) -> Demonstration:
        """
        the smoothed gco.Demonstration
        """
    @property
    def rms_angle(self) -> float:
        """
        rms removed, rad
        """
    @property
    def rms_position(self) -> float:
        """
        rms removed, m
        """
    @property
    def strength_orientation(self) -> float:
        """
        GCV lambda, orientations
        """
    @property
    def strength_position(self) -> float:
        """
        GCV lambda, positions
        """
class GeneralizedCylinder:
    """
    A generalized cylinder encoded from m >= 3 aligned demonstrations (paper Eq. 1-2, 6).
    
    Build it with ``GeneralizedCylinder.encode``. The centre axis is the mean of the aligned
    positions; frames are rotation-minimizing (double reflection), not Frenet, so they are defined on
    straight segments and do not flip at inflections. Each cross section is a closed periodic cubic
    spline through the m points, in polar form in the section's whitened coordinates: exact for
    points on a circle or ellipse and star-shaped about the axis, so the boundary point along a ray
    is unique. Degenerate sections (coincident or collinear points) are a circle of
    ``minimum_radius``; no query returns NaN.
    """
    @staticmethod
    def encode(positions: typing.Any, orientations: typing.Any = None, minimum_radius: typing.SupportsFloat | typing.SupportsIndex = 0.001, boundary_samples: typing.SupportsInt | typing.SupportsIndex = 64, tangent_span: typing.SupportsFloat | typing.SupportsIndex = 0.005) -> GeneralizedCylinder:
        """
        Encode a generalized cylinder.
        
        Parameters
        ----------
        positions : (m, n, 3) array, a sequence of m (n, 3) arrays, or a gco.AlignedSet
            Aligned demonstration positions, metres; m >= 3, n >= 2.
        orientations : (m, n, 4) array of unit quaternions (x, y, z, w), optional
            Needed by the orientation constraint. None (the default) means none; an empty one ([],
            a (0, 4) array) is an error. Must be None when an AlignedSet is given.
        minimum_radius : float
            Radius floor and the radius of degenerate sections, metres.
        boundary_samples : int
            Default boundary resolution of ``mesh``.
        tangent_span : float
            Axis tangents are central chords reaching at least this far on each side, metres (keeps
            section planes steady where the demonstrations hover while the tile tilts).
        
        Returns
        -------
        GeneralizedCylinder
        
        Raises
        ------
        ValueError
            Fewer than 3 or more than 200 demonstrations, wrong shapes, empty orientations, mismatched
            lengths, non-finite values.
        """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def area(self, s: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        Area of section s (Eq. 6), m².
        """
    def boundary_point(self, s: typing.SupportsInt | typing.SupportsIndex, angle: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        g_s: (3,) boundary point of section s along the ray at ``angle``.
        """
    def boundary_radius(self, s: typing.SupportsInt | typing.SupportsIndex, angle: typing.Any) -> typing.Any:
        """
        |g_s Γ(s)|: distance from the axis to the boundary along the ray at ``angle`` (radians from ν
        towards ξ) in section s. ``angle`` may be a float or a 1-D array.
        """
    def contains(self, p: typing.Any) -> typing.Any:
        """
        Whether p (3,) lies inside the tube, or a (N,) bool array for p of shape (N, 3).
        """
    def degenerate(self, s: typing.SupportsInt | typing.SupportsIndex) -> bool:
        """
        True when section s is the minimum-radius circle.
        """
    def frame(self, s: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        (3, 3) frame of section s; columns tangent, ν, ξ (rotation-minimizing).
        """
    def frames(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (n, 3, 3) all frames; [s, :, 0] tangent, [s, :, 1] ν, [s, :, 2] ξ.
        """
    def local(self, s: typing.SupportsInt | typing.SupportsIndex, p: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (2,) coordinates of p in the (ν, ξ) plane of section s.
        """
    def mesh(self, boundary_samples: typing.SupportsInt | typing.SupportsIndex = 64) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n * boundary_samples, 3) boundary points for plotting; row s * boundary_samples + j is g_s at
        angle 2πj / boundary_samples. ValueError for boundary_samples outside [3, 4096] or more than
        10^7 points (n * boundary_samples).
        """
    def nearest_section(self, p: typing.Any) -> int:
        """
        Index of the section whose plane p lies on (no inside test).
        """
    def sample(self, s: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        A (3,) point uniformly distributed inside section s, reproducible from ``seed``.
        """
    def section_of(self, p: typing.Any) -> typing.Any:
        """
        Index of the section containing p, or None when p is outside.
        """
    @property
    def areas(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (n,) section areas, Eq. 6 (½∮ x dy − y dx), m².
        """
    @property
    def axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n, 3) centre axis Γ, the mean of the aligned positions (Eq. 2).
        """
    @property
    def minimum_radius(self) -> float:
        """
        Radius floor of every section, metres.
        """
    @property
    def orientations(self) -> typing.Any:
        """
        (m, n, 4) the aligned orientations, or None.
        """
    @property
    def positions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m, n, 3) the aligned positions it was encoded from.
        """
    @property
    def sections(self) -> int:
        """
        Number of sections n.
        """
class Reproduction:
    """
    A trajectory reproduced inside a GC (Eq. 3-5).
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n - start_section, 3) waypoints, one per section from start_section on.
        """
    @property
    def similarity_ratio(self) -> float:
        """
        η = |p0 Γ| / |g Γ| (> 1 when p0 is outside the section).
        """
    @property
    def start_section(self) -> int:
        """
        First section.
        """
class CriticalPolicy:
    """
    Where critical orientations are placed.
    
    Members:
    
      Single : The paper's single one, at the insertion point.
    
      NearPlane : Every waypoint within component_half_diagonal of the installation plane (Table 2).
    
      EverySection : One per waypoint.
    """
    EverySection: typing.ClassVar[CriticalPolicy]
    NearPlane: typing.ClassVar[CriticalPolicy]
    Single: typing.ClassVar[CriticalPolicy]
    __members__: typing.ClassVar[dict[str, CriticalPolicy]]
    @typing.overload
    def __eq__(self, other: CriticalPolicy) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: CriticalPolicy) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Spread:
    """
    How NearPlane with k > 0 chooses its k waypoints.
    
    Members:
    
      Even : Evenly by index (Table 2 as the paper describes it).
    
      Adaptive : Greedily where the slerp between keys departs most from the demonstrations' mean.
    """
    Adaptive: typing.ClassVar[Spread]
    Even: typing.ClassVar[Spread]
    __members__: typing.ClassVar[dict[str, Spread]]
    @typing.overload
    def __eq__(self, other: Spread) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Spread) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class CriticalOrientations:
    """
    Critical orientations: waypoint indices and their averages.
    """
    def __init__(self, indices: typing.Any, orientations: typing.Any, insertion: typing.SupportsInt | typing.SupportsIndex = -1) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def indices(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (k,) waypoint indices, increasing.
        """
    @property
    def insertion(self) -> int:
        """
        Insertion point ŝ as a waypoint index (-1 if before the trajectory).
        """
    @property
    def orientations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 4]"]:
        """
        (k, 4) quaternions (x, y, z, w).
        """
class OrientedBox:
    """
    A box: centre and axes given by its pose, full edge lengths in metres.
    
    Parameters
    ----------
    name : str
        What it is ("tile", "flange_x3", "duct"): collisions report it.
    size : (3,) array
        Edge lengths (m), each positive.
    pose : (7,) array
        Centre and orientation (x, y, z, qx, qy, qz, qw), unit quaternion.
    
    Raises ValueError for a non-positive or non-finite size or a bad pose.
    """
    def __getstate__(self) -> tuple[str, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], numpy.typing.NDArray[numpy.float64]]:
        ...
    def __init__(self, name: str, size: typing.Any, pose: typing.Any) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def volume(self) -> float:
        """
        Volume in m³.
        """
    @property
    def name(self) -> str:
        """
        The box's name
        """
    @name.setter
    def name(self, arg0: str) -> None:
        ...
    @property
    def pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (7,) centre and orientation (x, y, z, qx, qy, qz, qw)
        """
    @pose.setter
    def pose(self, arg1: typing.Any) -> None:
        ...
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) edge lengths, m
        """
    @size.setter
    def size(self, arg1: typing.Any) -> None:
        ...
class Collision:
    """
    What collided, and where along a path.
    
    Attributes
    ----------
    waypoint : int
        The waypoint, or the start of the segment (waypoint → waypoint + 1) that collides.
    fraction : float
        0 at the waypoint itself; in (0, 1) for a contact between it and the next waypoint.
    body : str
        The carried component's name ("tile" when unnamed) or a robot link name.
    obstacle : str
        The obstacle's name, or the robot link that ``body`` is inside (kind "robot" or "self").
    kind : str
        "obstacle" (a world box), "robot" (the carried component inside a robot link) or "self"
        (a robot link inside another, non-adjacent one).
    """
    def __repr__(self) -> str:
        ...
    @property
    def body(self) -> str:
        ...
    @property
    def fraction(self) -> float:
        ...
    @property
    def kind(self) -> str:
        ...
    @property
    def obstacle(self) -> str:
        ...
    @property
    def waypoint(self) -> int:
        ...
class SweepReport:
    """
    The result of checking a whole path.
    
    Attributes
    ----------
    collision_free : bool
    first : Collision or None
        The earliest collision along the path.
    colliding_waypoints : (K,) int64 array
        Sorted waypoints whose pose collides or (continuous sweeps) whose motion to the next does.
    min_distance : float
        Smallest signed distance over the waypoints between any body and any obstacle (m, real
        shapes; negative = penetration depth); inf with no obstacles; nan when the sweep was
        called with measure_distance=False.
    """
    def __bool__(self) -> bool:
        """
        True when the path is collision free.
        """
    def __repr__(self) -> str:
        ...
    @property
    def colliding_waypoints(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def collision_free(self) -> bool:
        ...
    @property
    def first(self) -> typing.Any:
        ...
    @property
    def min_distance(self) -> float:
        ...
class TubeCollision:
    """
    A slab of the cylinder that meets an obstacle.
    """
    def __repr__(self) -> str:
        ...
    @property
    def obstacle(self) -> str:
        ...
    @property
    def section(self) -> int:
        """
        the slab from this section to the next
        """
class TubeReport:
    """
    The tube check: the generalized cylinder's slabs against the obstacles.
    
    Attributes
    ----------
    collision_free : bool
    collisions : list of TubeCollision
        Every (slab, obstacle) that meets, by section.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def collision_free(self) -> bool:
        ...
    @property
    def collisions(self) -> list[TubeCollision]:
        ...
class Scene:
    """
    The FCL collision scene: static obstacle boxes (grid tees, slab, ducts, pipes), the carried
    component held at the tool, and optionally the robot's link shapes.
    
    Contacts shallower than ``contact_tolerance`` (default 0.5 mm) are not collisions: every body
    is tested eroded by it on every face, so a tile resting on the flanges is not colliding.
    Continuous sweeps also check the motion between waypoints (linear position + slerp for pose
    paths, linear joints for joint paths) by conservative bisection down to ``resolution``
    (default 0.1 mm). See gco/scene.hpp for the guarantees.
    """
    def __copy__(self) -> Scene:
        ...
    def __deepcopy__(self, memo: dict) -> Scene:
        ...
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def add_obstacle(self, box: OrientedBox) -> None:
        """
        Adds a static world box (name must be unique and non-empty).
        """
    def add_obstacles(self, boxes: collections.abc.Sequence[OrientedBox]) -> None:
        """
        Adds several boxes; a bad one leaves the scene unchanged.
        """
    def check_configuration(self, q: typing.Any) -> typing.Any:
        """
        Collision of the robot's links and the carried component at joint values q (dof,).
        
        Returns
        -------
        Collision or None
        """
    def check_cylinder(self, gc: GeneralizedCylinder, boundary_samples: typing.SupportsInt | typing.SupportsIndex = 12) -> TubeReport:
        """
        The tube check: every slab between consecutive sections of ``gc`` (the convex hull of
        ``boundary_samples`` boundary points of its two sections) against the obstacles.
        
        Returns
        -------
        TubeReport
        """
    def check_pose(self, tool_pose: typing.Any) -> typing.Any:
        """
        Collision of the carried component at a tool pose (7,) in the world frame.
        
        Returns
        -------
        Collision or None
        """
    def check_robot_clearance(self, q: typing.Any, clearance: typing.SupportsFloat | typing.SupportsIndex) -> typing.Any:
        """
        The carried component closer than ``clearance`` (m, the real shapes) to a robot link other
        than the holding links at joint values q, or a link inside another non-adjacent link: what a
        physically possible start must be free of (Planner.check_start uses it).
        
        Returns
        -------
        Collision or None
        """
    def clear_carried(self) -> None:
        ...
    def clear_robot(self) -> None:
        ...
    def distance(self, tool_pose: typing.Any) -> float:
        """
        Signed distance (m) between the carried component and the obstacles at a tool pose (7,):
        > 0 clearance, 0 touching, < 0 minus the deepest penetration; inf with no obstacles.
        """
    def distance_configuration(self, q: typing.Any) -> float:
        """
        The same over the robot's links and the carried component at q.
        """
    def set_carried(self, component_in_tool_frame: OrientedBox) -> None:
        """
        Sets the carried component (the tile); its pose is relative to the tool frame (the tip, tcp).
        """
    def set_robot(self, robot: Robot) -> None:
        """
        Takes the robot's box/cylinder/sphere link shapes and a copy of it for forward kinematics
        (the base pose as set on the robot at this call).
        """
    def sweep_joints(self, q_path: typing.Any, continuous: bool = True, measure_distance: bool = True) -> SweepReport:
        """
        Checks the robot's links and the carried component along a joint path (N, dof).
        
        Returns
        -------
        SweepReport
        """
    def sweep_poses(self, tool_path: typing.Any, continuous: bool = True, measure_distance: bool = True) -> SweepReport:
        """
        Checks the carried component along a tool path (N, 7); continuous also between waypoints.
        measure_distance=False skips min_distance (then nan), several times faster.
        
        Returns
        -------
        SweepReport
        """
    @property
    def carried(self) -> typing.Any:
        """
        The carried component (tool frame) or None.
        """
    @property
    def contact_tolerance(self) -> float:
        """
        Contacts shallower than this (m) are not collisions.
        """
    @contact_tolerance.setter
    def contact_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def has_robot(self) -> bool:
        ...
    @property
    def holding_links(self) -> list[str]:
        """
        Links the carried component may touch (the tool that holds it).
        """
    @holding_links.setter
    def holding_links(self, arg1: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def obstacles(self) -> list[OrientedBox]:
        """
        The obstacle boxes, in order added.
        """
    @property
    def resolution(self) -> float:
        """
        Motion resolution of continuous sweeps (m), finite and >= 1e-6.
        """
    @resolution.setter
    def resolution(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def robot_checks(self) -> bool:
        """
        Check the carried component against the robot and robot self-collision.
        """
    @robot_checks.setter
    def robot_checks(self, arg1: bool) -> None:
        ...
class Method:
    """
    Planning method of the paper's experiments.
    
    Members:
    
      GC : positions from the cylinder, position-only IK (baseline)
    
      GCO : GC with critical orientations
    
      GCT : GC with trajectory adaptation
    
      GCOT : GCO with trajectory adaptation
    """
    GC: typing.ClassVar[Method]
    GCO: typing.ClassVar[Method]
    GCOT: typing.ClassVar[Method]
    GCT: typing.ClassVar[Method]
    __members__: typing.ClassVar[dict[str, Method]]
    @typing.overload
    def __eq__(self, other: Method) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Method) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class StartCase:
    """
    How the start relates to the cylinder (paper Fig. 15).
    
    Members:
    
      InsideCylinder
    
      Coplanar
    
      Outside
    """
    Coplanar: typing.ClassVar[StartCase]
    InsideCylinder: typing.ClassVar[StartCase]
    Outside: typing.ClassVar[StartCase]
    __members__: typing.ClassVar[dict[str, StartCase]]
    @typing.overload
    def __eq__(self, other: StartCase) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: StartCase) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PlanStatus:
    """
    Outcome of planning, before any execution.
    
    Members:
    
      Ok
    
      IkFailed
    
      Collision
    """
    Collision: typing.ClassVar[PlanStatus]
    IkFailed: typing.ClassVar[PlanStatus]
    Ok: typing.ClassVar[PlanStatus]
    __members__: typing.ClassVar[dict[str, PlanStatus]]
    @typing.overload
    def __eq__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PlannerOptions:
    """
    Options of Planner.plan. Every field is a keyword of the constructor.
    
    method : Method or "GC" | "GCO" | "GCT" | "GCOT"
    policy, k : critical-orientation policy (CriticalPolicy) and, for NearPlane, k of them (0 = all)
    spread : how NearPlane chooses its k (Spread.Even or Spread.Adaptive)
    plane_point, plane_normal : the installation plane (world frame)
    component_half_diagonal : half the carried component's largest bounding-box diagonal (m)
    insertion_window : (begin, end) fractions of the sections searched for the insertion point
    minimum_radius : floor of the cross-section radius (m)
    coplanar_tolerance : distance (m) under which a start counts as on section 0's plane
    connection_spacing : spacing (m) of adaptation lines, 0 = the demos' mean spacing
    validate, continuous : sweep the path through the scene, also between waypoints
    seed : first waypoint sample (Outside case) and IK restarts
    guide, shift_ratio : corrective demonstration index and ρ (paper Eq. 10, Fig. 17)
    follow_guide : Eq. 10 at every section, positions and critical orientations (our extension)
    ik_position_tolerance, ik_orientation_tolerance, ik_max_iterations, ik_restarts, max_joint_step
    """
    continuous: bool
    policy: CriticalPolicy
    spread: Spread
    validate: bool
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def anchor_goal(self) -> bool:
        """
        goal anchoring: the plan ends on the target seat (our extension of Eq. 3-5)
        """
    @anchor_goal.setter
    def anchor_goal(self, arg0: bool) -> None:
        ...
    @property
    def anchor_hold(self) -> float:
        """
        metres at the end already on the anchored path
        """
    @anchor_hold.setter
    def anchor_hold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def anchor_length(self) -> float:
        """
        metres of axis over which eta fades to 0 before the seat
        """
    @anchor_length.setter
    def anchor_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def component_half_diagonal(self) -> float:
        ...
    @component_half_diagonal.setter
    def component_half_diagonal(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def connection_spacing(self) -> float:
        ...
    @connection_spacing.setter
    def connection_spacing(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def coplanar_tolerance(self) -> float:
        ...
    @coplanar_tolerance.setter
    def coplanar_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def follow_guide(self) -> bool:
        """
        Eq. 10 at every section, for positions and critical orientations (our extension)
        """
    @follow_guide.setter
    def follow_guide(self, arg0: bool) -> None:
        ...
    @property
    def guide(self) -> int:
        """
        index of the corrective demonstration (-1: none)
        """
    @guide.setter
    def guide(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def ik_max_iterations(self) -> int:
        ...
    @ik_max_iterations.setter
    def ik_max_iterations(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def ik_orientation_tolerance(self) -> float:
        ...
    @ik_orientation_tolerance.setter
    def ik_orientation_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ik_position_tolerance(self) -> float:
        ...
    @ik_position_tolerance.setter
    def ik_position_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ik_restarts(self) -> int:
        ...
    @ik_restarts.setter
    def ik_restarts(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def insertion_before_plane(self) -> bool:
        """
        search the insertion point only before the axis reaches the plane
        """
    @insertion_before_plane.setter
    def insertion_before_plane(self, arg0: bool) -> None:
        ...
    @property
    def insertion_window(self) -> tuple[float, float]:
        ...
    @insertion_window.setter
    def insertion_window(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def k(self) -> int:
        ...
    @k.setter
    def k(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_joint_step(self) -> float:
        ...
    @max_joint_step.setter
    def max_joint_step(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def method(self) -> Method:
        ...
    @method.setter
    def method(self, arg1: typing.Any) -> None:
        ...
    @property
    def minimum_radius(self) -> float:
        ...
    @minimum_radius.setter
    def minimum_radius(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def plane_normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @plane_normal.setter
    def plane_normal(self, arg1: typing.Any) -> None:
        ...
    @property
    def plane_point(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @plane_point.setter
    def plane_point(self, arg1: typing.Any) -> None:
        ...
    @property
    def seat_symmetry(self) -> int:
        """
        equivalent yaws of the seated component (square tile 4, rectangle 2), 1..360
        """
    @seat_symmetry.setter
    def seat_symmetry(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_ratio(self) -> float:
        ...
    @shift_ratio.setter
    def shift_ratio(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def start_clearance(self) -> float:
        """
        m: a possible start keeps the carried component this far from the robot
        """
    @start_clearance.setter
    def start_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class StageTimes:
    """
    Milliseconds per planning stage.
    """
    def as_dict(self) -> dict:
        ...
    @property
    def encode_ms(self) -> float:
        ...
    @property
    def ik_ms(self) -> float:
        ...
    @property
    def orientation_ms(self) -> float:
        ...
    @property
    def plan_ms(self) -> float:
        """
        encoding to IK, the paper's computation time
        """
    @property
    def reproduce_ms(self) -> float:
        ...
    @property
    def total_ms(self) -> float:
        """
        plan_ms + validation_ms
        """
    @property
    def tube_ms(self) -> float:
        """
        the tube check (inside validation_ms)
        """
    @property
    def validation_ms(self) -> float:
        """
        the whole validation: tube check plus sweep
        """
class Plan:
    """
    A planned, validated trajectory (see Planner.plan).
    """
    def __repr__(self) -> str:
        ...
    @property
    def collision(self) -> SweepReport:
        """
        SweepReport of the validation
        """
    @property
    def connection(self) -> int:
        """
        waypoints of the connecting line before the cylinder part
        """
    @property
    def critical_indices(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        waypoint indices constrained to a critical orientation
        """
    @property
    def cylinder(self) -> GeneralizedCylinder | None:
        """
        the (adapted) GeneralizedCylinder used
        """
    @property
    def first_ik_failure(self) -> int:
        ...
    @property
    def first_section(self) -> int:
        ...
    @property
    def ik_status(self) -> list:
        """
        IkStatus per waypoint
        """
    @property
    def insertion(self) -> int:
        """
        waypoint index of the insertion point
        """
    @property
    def joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, dof) joint path
        """
    @property
    def method(self) -> Method:
        ...
    @property
    def poses(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 7) tcp poses (x, y, z, qx, qy, qz, qw), world frame
        """
    @property
    def similarity_ratio(self) -> float:
        """
        η of the reproduction
        """
    @property
    def start_case(self) -> StartCase:
        ...
    @property
    def status(self) -> PlanStatus:
        ...
    @property
    def times(self) -> StageTimes:
        ...
    @property
    def tube(self) -> TubeReport:
        """
        TubeReport: the cylinder against the obstacles, checked before IK
        """
class StartCheck:
    """
    A start pose's configuration and its robot contacts.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def ik(self) -> IkResult:
        ...
    @property
    def possible(self) -> bool:
        ...
    @property
    def robot_contact(self) -> typing.Any:
        """
        Collision of kind 'robot' or 'self' at the start, or None
        """
class Planner:
    """
    The GCO planner for one robot in one scene (paper Figs. 9, 13, 14, 16).
    
    Parameters
    ----------
    robot : Robot (its base pose set: poses are in the world frame)
    scene : Scene (the FCL scene the plan is validated in)
    """
    def __init__(self, robot: Robot, scene: Scene) -> None:
        ...
    def check_start(self, start: typing.Any, options: PlannerOptions = ..., seed_q: typing.Any = None) -> StartCheck:
        """
        Where the robot stands at a start tool pose (7,), as plan() starts from it, and whether that is
        physically possible: the full-pose IK (``ik``) and any contact of the carried component with the
        robot or of the robot with itself there (``robot_contact``, a Collision or None).
        
        Returns
        -------
        StartCheck (``possible`` is True when IK converged and nothing is inside the robot)
        """
    def plan(self, demonstrations: AlignedSet, start: typing.Any, target: typing.Any, options: PlannerOptions = ..., seed_q: typing.Any = None) -> Plan:
        """
        Plan from a start tool pose (7,) to a target tool pose (7,).
        
        GC/GCO reproduce inside the demonstrations' own cylinder; GCT/GCOT translate the demonstrations
        to the target and adapt to the start (inside / coplanar / outside). Returns a Plan; raises
        ValueError on bad input. Releases the GIL.
        """
    def plan_from_joints(self, demonstrations: AlignedSet, start_q: typing.Any, target: typing.Any, options: PlannerOptions = ...) -> Plan:
        """
        Plan from a joint configuration (its FK is the start; it seeds the IK).
        """
    @property
    def robot(self) -> Robot:
        """
        a copy of the planner's robot
        """
    @property
    def scene(self) -> Scene:
        """
        a copy of the planner's FCL scene
        """
class Passage:
    """
    A tile's passage through a grid opening at one twist.
    """
    def __repr__(self) -> str:
        ...
    @property
    def height(self) -> float:
        """
        Height (m) above the grid plane a rigid slide at that tilt needs
        """
    @property
    def minimum_tilt(self) -> float:
        """
        The smallest tilt (rad) whose slice through the tees fits the opening
        """
class TransferOptions:
    """
    Options of plan_transfer (angles in rad, times in s); each set value is range-checked.
    
    Attributes
    ----------
    max_planning_time : float
        Bound on RRT-Connect's search, (0, 600] s (planning stops at the first path).
    check_resolution : float
        Longest joint-space step OMPL's motion checker takes unchecked, (0, 1] rad.
    range : float
        RRT-Connect's extension step, rad; 0: OMPL's default.
    waypoint_spacing : float
        Largest joint step between waypoints of the returned path, (0, 1] rad.
    seed : int
        Seeds the state sampler and the simplifier.
    attempts : int
        Plans tried when the continuous sweep finds a contact between checked states, [1, 16];
        each retry halves check_resolution and takes the next seed.
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def attempts(self) -> int:
        ...
    @attempts.setter
    def attempts(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def check_resolution(self) -> float:
        ...
    @check_resolution.setter
    def check_resolution(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_planning_time(self) -> float:
        ...
    @max_planning_time.setter
    def max_planning_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range(self) -> float:
        ...
    @range.setter
    def range(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def waypoint_spacing(self) -> float:
        ...
    @waypoint_spacing.setter
    def waypoint_spacing(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class TransferStatus:
    """
    Outcome of plan_transfer.
    
    Members:
    
      Ok : found, simplified and proven by the continuous sweep
    
      StartInCollision : the start is not valid
    
      GoalInCollision : the goal is not valid
    
      NoPath : no path within max_planning_time
    
      SweepCollision : every attempt met something between OMPL's checked states
    """
    GoalInCollision: typing.ClassVar[TransferStatus]
    NoPath: typing.ClassVar[TransferStatus]
    Ok: typing.ClassVar[TransferStatus]
    StartInCollision: typing.ClassVar[TransferStatus]
    SweepCollision: typing.ClassVar[TransferStatus]
    __members__: typing.ClassVar[dict[str, TransferStatus]]
    @typing.overload
    def __eq__(self, other: TransferStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TransferStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class TransferResult:
    """
    A planned transfer.
    
    Attributes
    ----------
    status : TransferStatus
    path : (N, dof) array
        The joint path from the start to the goal (empty unless status is Ok).
    planning_ms, simplify_ms, validation_ms : float
        RRT-Connect, OMPL's simplifier and the continuous sweeps, over all attempts.
    attempts, planned_states, simplified_states : int
    collision : Collision
        What the start, the goal or the last sweep met (status is not Ok).
    sweep : SweepReport
        The final continuous sweep.
    """
    def ok(self) -> bool:
        ...
    @property
    def attempts(self) -> int:
        ...
    @property
    def collision(self) -> Collision:
        ...
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def planned_states(self) -> int:
        ...
    @property
    def planning_ms(self) -> float:
        ...
    @property
    def simplified_states(self) -> int:
        ...
    @property
    def simplify_ms(self) -> float:
        ...
    @property
    def status(self) -> TransferStatus:
        ...
    @property
    def sweep(self) -> SweepReport:
        ...
    @property
    def validation_ms(self) -> float:
        ...
class WorksiteObstacle:
    """
    One [[obstacles]] box of a scene file: name, size (m), position (m), rpy (degrees).
    """
    @property
    def name(self) -> str:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def rpy(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class WorksiteFeed:
    """
    [feed] of a scene file: position (m); yaw (degrees), lift, approach, slide, rail (m), each None
    when the file leaves it out.
    """
    @property
    def approach(self) -> float | None:
        ...
    @property
    def lift(self) -> float | None:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def rail(self) -> float | None:
        ...
    @property
    def slide(self) -> float | None:
        ...
    @property
    def yaw(self) -> float | None:
        ...
class WorksiteTool:
    """
    [tool] of a scene file, each key None when the file leaves it out.
    """
    @property
    def com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"] | None:
        ...
    @property
    def grip(self) -> float | None:
        ...
    @property
    def inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"] | None:
        ...
    @property
    def mass(self) -> float | None:
        ...
    @property
    def retract(self) -> float | None:
        ...
    @property
    def settle(self) -> float | None:
        ...
    @property
    def stop(self) -> float | None:
        ...
    @property
    def switch_timeout(self) -> float | None:
        ...
    @property
    def vacuum_output(self) -> int | None:
        ...
    @property
    def vacuum_switch(self) -> int | None:
        ...
class WorksiteTolerance:
    """
    [tolerance] of a scene file: sigmas in m, tee_twist and grid_rotation in degrees, 0 when left
    out; seed.
    """
    @property
    def grid_offset(self) -> float:
        ...
    @property
    def grid_rotation(self) -> float:
        ...
    @property
    def plane_height(self) -> float:
        ...
    @property
    def seed(self) -> int:
        ...
    @property
    def tee_offset(self) -> float:
        ...
    @property
    def tee_twist(self) -> float:
        ...
    @property
    def tile_size(self) -> float:
        ...
class WorksiteDescription:
    """
    A validated scene file, its values as the file states them (m, degrees). gco.worksite.Worksite
    is built from it.
    """
    @property
    def base_link(self) -> str | None:
        ...
    @property
    def base_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def base_yaw(self) -> float | None:
        ...
    @property
    def cols(self) -> int:
        ...
    @property
    def demonstration_cells(self) -> list[typing.Annotated[list[int], "FixedSize(2)"]]:
        ...
    @property
    def extends(self) -> list[str]:
        ...
    @property
    def feed(self) -> WorksiteFeed | None:
        ...
    @property
    def flange_thickness(self) -> float:
        ...
    @property
    def module(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def obstacles(self) -> list[WorksiteObstacle]:
        ...
    @property
    def origin(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def path(self) -> str:
        ...
    @property
    def plane_height(self) -> float:
        ...
    @property
    def platform_size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"] | None:
        ...
    @property
    def rows(self) -> int:
        ...
    @property
    def slab_height(self) -> float:
        ...
    @property
    def slab_thickness(self) -> float:
        ...
    @property
    def target_cells(self) -> list[typing.Annotated[list[int], "FixedSize(2)"]]:
        ...
    @property
    def tee_depth(self) -> float:
        ...
    @property
    def tee_width(self) -> float:
        ...
    @property
    def tile_mass(self) -> float | None:
        ...
    @property
    def tile_size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def tip_link(self) -> str | None:
        ...
    @property
    def tolerance(self) -> WorksiteTolerance:
        ...
    @property
    def tool(self) -> WorksiteTool | None:
        ...
    @property
    def urdf(self) -> str:
        ...
    @property
    def web_thickness(self) -> float:
        ...
class WorksiteLimits:
    """
    Bounds of what a scene file may say (gco/worksite.hpp).
    """
    max_angle: typing.ClassVar[float] = 360.0
    max_bytes: typing.ClassVar[int] = 1048576
    max_extends: typing.ClassVar[int] = 8
    max_grid_cells: typing.ClassVar[int] = 2500
    max_grid_side: typing.ClassVar[int] = 200
    max_length: typing.ClassVar[float] = 1000.0
    max_mass: typing.ClassVar[float] = 1000.0
    max_urdf_bytes: typing.ClassVar[int] = 16777216
    min_length: typing.ClassVar[float] = 1e-06
class DemonstrationRecord:
    """
    One demonstration as its file states it: name, cell ((-1, -1) when its file name has none),
    frame (the link whose poses these are) and the demonstration.
    """
    @property
    def cell(self) -> typing.Annotated[list[int], "FixedSize(2)"]:
        ...
    @property
    def demonstration(self) -> Demonstration:
        ...
    @property
    def frame(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
def align(demos: typing.Any, reference: AlignmentReference = AlignmentReference.Medoid, band: typing.SupportsInt | typing.SupportsIndex = -1) -> tuple[AlignedSet, numpy.typing.NDArray[numpy.float64], int]:
    """
    Aligns demonstrations that already have the same length n onto a reference by DTW.
    
    For reference index j the path matches a run [lo, hi] of a demo's samples; the aligned sample is
    the demo at fractional index (lo + hi) / 2 (positions linear, orientations slerp).
    
    Returns
    -------
    aligned : gco.AlignedSet
    costs : (m,) array, DTW cost of each demo to the reference
    reference : int
    """
def average_quaternion(q: typing.Any, weights: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Markley et al. (2007) average quaternion (paper Eq. 7-9).
    
    Parameters
    ----------
    q : (N, 4) array of quaternions (x, y, z, w); rows are normalised, signs do not matter.
        Or (S, K, 4): S sets of K, averaged in one call (the GIL released).
    weights : (N,) array of positive weights, optional (default all 1); (S, K) with sets.
    
    Returns
    -------
    (4,) array, or (S, 4) for sets (row s exactly the average of set s alone)
        The unit eigenvector of the largest eigenvalue of M = Σ w_i q_i q_iᵀ, with w >= 0.
    
    Raises
    ------
    ValueError
        Empty set, zero, negative or non-finite weights, zero or non-finite quaternions.
    """
def bundle_csv_cell(path: str) -> typing.Annotated[list[int], "FixedSize(2)"]:
    """
    The (row, col) in a bundle CSV's name cell_<row>_<col>_<name>.csv; ValueError otherwise.
    """
def bundle_csv_files(directory: str) -> list[str]:
    """
    A bundle directory's CSVs, sorted by name; ValueError for one without a cell in its name.
    """
def check_demonstration_rows(where: str, time: typing.Any, positions: typing.Any, orientations: typing.Any, first_row: typing.SupportsInt | typing.SupportsIndex = 2, lines: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> None:
    """
    The checks every demonstration's rows pass (at least 2 samples, finite, within bounds, unit
    quaternions, increasing time); ValueError naming ``where`` and the row (``lines[i]``, else
    ``first_row + i``).
    """
def check_rates(time: typing.Any, positions: typing.Any, velocities: typing.Any, accelerations: typing.Any, velocity_limits: typing.Any, acceleration_limits: typing.Any, tolerance: typing.SupportsFloat | typing.SupportsIndex) -> typing.Any:
    """
    The first place where recorded rates depart from timed_trajectory's rule (at rest at both ends,
    inside the time-weighted mean of the two segments' velocities and their change over the half
    segments) by more than ``tolerance`` x the limit, or pass the limits x (1 + tolerance): None,
    or (kind, sample, joint, got, want) with kind one of "segment velocity", "velocity",
    "acceleration", "velocity limit", "acceleration limit".
    
    Raises
    ------
    ValueError
        Sizes that do not agree, fewer than 2 samples, time that does not strictly increase.
    """
def component_half_diagonal(size: typing.Any) -> float:
    """
    Half the diagonal of a box of these edge lengths (m): the near-plane rule's
    ``component_half_diagonal``, for square and rectangular tiles alike.
    """
def connect_start(demonstrations: AlignedSet, start: typing.Any, spacing: typing.SupportsFloat | typing.SupportsIndex) -> AlignedSet:
    """
    Straight lines from the start pose (7,) to every demonstration's first sample, prepended.
    """
def critical_orientations(gc: GeneralizedCylinder, policy: CriticalPolicy = CriticalPolicy.Single, k: typing.SupportsInt | typing.SupportsIndex = 0, plane_point: typing.Any = ..., plane_normal: typing.Any = ..., component_half_diagonal: typing.SupportsFloat | typing.SupportsIndex = 0.0, window_begin: typing.SupportsFloat | typing.SupportsIndex = 0.05, window_end: typing.SupportsFloat | typing.SupportsIndex = 0.95, trajectory: typing.Any = None, spread: Spread = Spread.Even, profile_start: typing.Any = None, profile_final: typing.Any = None, anchored_from: typing.SupportsInt | typing.SupportsIndex = -1) -> CriticalOrientations:
    """
    Critical orientations (paper Fig. 13 and Table 2).
    
    Parameters
    ----------
    gc : GeneralizedCylinder (encoded with orientations)
    policy : CriticalPolicy
        Single: the average at the insertion point. NearPlane: every waypoint within
        ``component_half_diagonal`` of the installation plane, plus the insertion point.
        EverySection: every waypoint.
    k : int
        NearPlane only: 0 = all near-plane waypoints, else k spread evenly among them; in
        [0, 10^6].
    plane_point, plane_normal : (3,) arrays
        The installation plane.
    component_half_diagonal : float
        Half the largest bounding-box diagonal of the carried component, metres.
    window_begin, window_end : float
        Insertion-point search window (fractions of the sections).
    trajectory : (r, 3) array or Reproduction, optional
        Waypoints covering the last r sections (default: the axis Γ). Indices refer to it.
    spread : Spread
        NearPlane with k > 0: Even, or Adaptive (see place_keys).
    profile_start, profile_final : (4,) quaternions, optional
        Adaptive only: the profile's first and last keys (default identity).
    anchored_from : int
        Adaptive only: rows from here on belong to the goal anchoring, which slerps them to the
        seat whatever the keys are, so no key is placed there (default -1: none).
    
    Returns
    -------
    CriticalOrientations
        ``indices`` (k,), ``orientations`` (k, 4), ``insertion``.
    """
def default_assets_dir() -> str:
    """
    Where ``gco:`` names resolve for the C++ library: $GCO_ASSETS_DIR, else the install's share/gco.
    """
def dtw(a: typing.Any, b: typing.Any, band: typing.SupportsInt | typing.SupportsIndex = -1, angle_scale: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> tuple[float, numpy.typing.NDArray[numpy.int64]]:
    """
    Exact dynamic time warping on positions or poses.
    
    Local cost, summed along the path: |p_a - p_b| (Euclidean distance; dtaidistance and tslearn
    instead take the root of the summed squared distances), plus angle_scale * angle(q_a, q_b) for
    poses: orientation weighted as preprocessing weighs arc length (metres per radian).
    
    Parameters
    ----------
    a : (N, 3) positions or (N, 7) poses (x, y, z, qx, qy, qz, qw)
    b : (M, 3) or (M, 7), as a
    band : int, default -1
        Sakoe-Chiba half-width |i - j| <= max(band, |N - M|), at most 2**30; < 0 for none.
    angle_scale : float, metres per radian (default PreprocessOptions().angle_scale); poses only
    
    Returns
    -------
    cost : float
        Sum of local costs along the path.
    path : (K, 2) int64 array
        Index pairs (i in a, j in b) from (0, 0) to (N - 1, M - 1).
    """
def fixed_transform(urdf_path: str, from_link: str, to_link: str) -> numpy.typing.NDArray[numpy.float64]:
    """
    The pose (x, y, z, qx, qy, qz, qw) of link ``to_link`` in the frame of ``from_link`` when every
    joint between them in the URDF's tree is fixed (``tool0`` to ``tcp``): what converts a pose
    recorded in one frame of the tool into another.
    
    Raises
    ------
    ValueError
        A missing or malformed URDF, an unknown link, or a chain that passes a movable joint (the
        message names it and its links).
    """
def insertion_point(gc: GeneralizedCylinder, begin: typing.SupportsFloat | typing.SupportsIndex = 0.05, end: typing.SupportsFloat | typing.SupportsIndex = 0.95) -> int:
    """
    Insertion point ŝ: the minimum-area section with index in [floor(begin (n-1)), ceil(end (n-1))].
    
    The window excludes the shared start and end where the demonstrations coincide by construction.
    """
def intersection_volume(a: OrientedBox, b: OrientedBox) -> float:
    """
    Exact volume of the intersection of two oriented boxes (m³).
    
    Box ``a`` is clipped as a convex polyhedron by the six half-spaces of ``b``; the volume of the
    result follows from the divergence theorem. Touching boxes give 0.
    """
def load_demonstration_csv(path: str) -> DemonstrationRecord:
    """
    Reads one demonstration CSV file; ValueError naming the file and the row.
    """
def load_demonstration_files(path: str) -> list[DemonstrationRecord]:
    """
    The demonstrations of a bundle directory's cell_R_C_*.csv files (sorted by name), or of one CSV file, as the files state them (frame not converted).
    """
def load_worksite(path: str, assets_dir: str = '') -> WorksiteDescription:
    """
    Reads and validates a scene TOML file (gco/worksite.hpp): ``extends`` and ``gco:`` names
    resolved (``assets_dir``: the package's assets; empty: default_assets_dir()).
    
    Raises
    ------
    ValueError
        One line, "<file>:<line>: <key>: <what>", for every problem with the file.
    """
def minimum_roll(chord: typing.SupportsFloat | typing.SupportsIndex, thickness: typing.SupportsFloat | typing.SupportsIndex, opening: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The smallest roll (rad) about a tile's length at which its cross-section spans at most
    ``opening``: chord cos + thickness sin <= opening; 0 when the chord fits unrolled. RuntimeError
    when the thickness alone exceeds the opening.
    """
def opening_passage(tile: typing.Any, opening: typing.Any, tee_depth: typing.SupportsFloat | typing.SupportsIndex, twist: typing.SupportsFloat | typing.SupportsIndex) -> Passage:
    """
    The minimum tilt at which a tile (chord, length, thickness) twisted by ``twist`` (rad) passes an
    opening (along the chord's axis, across it) through tees ``tee_depth`` deep, and the height above
    the grid plane of a rigid slide at that tilt. RuntimeError when no tilt passes.
    """
def orientation_profile(n: typing.SupportsInt | typing.SupportsIndex, start: typing.Any, critical: CriticalOrientations, final: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 4]"]:
    """
    (n, 4) orientation per waypoint: slerp between ``start`` at 0, the critical orientations at their
    indices, and ``final`` at n - 1 (quaternions x, y, z, w; consecutive rows share a hemisphere).
    ValueError for n outside [1, 10^6] or critical indices outside [0, n - 1] or not increasing.
    """
def parse_demonstration_csv(data: bytes, where: str) -> DemonstrationRecord:
    """
    The demonstration in the bytes of a CSV file (gco/demonstration_files.hpp); ValueError naming
    ``where`` and the row.
    """
def parse_worksite(text: str, path: str, assets_dir: str = '', lines: bool = True) -> WorksiteDescription:
    """
    load_worksite of TOML text standing for the file at ``path`` (its directory resolves relative
    paths; messages name ``path``, and its lines when ``lines``).
    """
def passage_height(length: typing.SupportsFloat | typing.SupportsIndex, thickness: typing.SupportsFloat | typing.SupportsIndex, tee_depth: typing.SupportsFloat | typing.SupportsIndex, tilt: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Height (m) above the grid plane of a tile (length, thickness) tilted by ``tilt`` with its near
    edge at the top of the tees: tee_depth + length sin(tilt) + thickness cos(tilt).
    """
def place_keys(reference: typing.Any, candidates: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], k: typing.SupportsInt | typing.SupportsIndex, start: typing.Any, final: typing.Any, forced: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> list[int]:
    """
    Adaptive key placement for a slerp profile over len(reference) waypoints.
    
    Keys start as ``start`` at 0, ``final`` at the last waypoint and the reference at ``forced``;
    then, k times, the candidate where the slerp between its neighbouring keys departs most from
    its reference orientation (N, 4) becomes a key (k in [0, 10^6]). Returns the chosen and forced
    indices, sorted.
    """
def plan_transfer(scene: Scene, robot: Robot, from_q: typing.Any, to_q: typing.Any, options: TransferOptions | None = None) -> TransferResult:
    """
    A collision-free joint path from ``from_q`` to ``to_q``: OMPL's RRT-Connect in the robot's joint
    box with ``scene`` as validity checker (its robot, carried component and obstacles), shortened by
    OMPL's simplifier, interpolated to ``options.waypoint_spacing`` and proven by the scene's
    continuous joint sweep. Reproducible from ``options.seed``.
    
    Raises
    ------
    ValueError
        Sizes other than the robot's dof, non-finite values, joints outside the limits.
    RuntimeError
        A scene without a robot.
    """
def preprocess(demos: typing.Any, options: typing.Any = None) -> Preprocessed:
    """
    Step 1 of the paper: validate, remove idle runs, RDP key points (position and orientation),
    resample to n by arc length keeping the key points, align all to the reference by DTW.
    
    Parameters
    ----------
    demos : sequence of gco.Demonstration
    options : gco.PreprocessOptions, optional
    
    Returns
    -------
    gco.Preprocessed
        ``.positions`` (m, n, 3), ``.orientations`` (m, n, 4), ``.aligned`` (gco.AlignedSet),
        ``.report`` (gco.PreprocessReport).
    
    Raises
    ------
    ValueError
        empty list, an invalid demonstration (the message names it), invalid options.
    """
def rdp_keypoints(demo: Demonstration, eps_position: typing.SupportsFloat | typing.SupportsIndex = 0.001, eps_angle: typing.SupportsFloat | typing.SupportsIndex = 0.01) -> numpy.typing.NDArray[numpy.int64]:
    """
    Ramer-Douglas-Peucker key points on position AND orientation.
    
    A sample survives when it departs from the chord between its kept neighbours by more than
    ``eps_position`` metres or ``eps_angle`` radians (the orientation chord is the slerp between the
    chord's end orientations at the sample's projection parameter; the time fraction for chords no
    longer than ``eps_position``), so an in-place tilt is kept.
    
    Returns
    -------
    (K,) int64 array of ascending sample indices, first and last included.
    
    Raises
    ------
    ValueError
        on a negative or NaN tolerance.
    """
def remove_idle(demo: Demonstration, idle_position: typing.SupportsFloat | typing.SupportsIndex = 1e-05, idle_angle: typing.SupportsFloat | typing.SupportsIndex = 1e-05) -> Demonstration:
    """
    Removes idle runs: samples where neither position (> idle_position m) nor orientation
    (> idle_angle rad) changed since the last kept sample. Keeps the first sample and at least 2.
    
    Returns
    -------
    gco.Demonstration
    """
def reproduce(gc: GeneralizedCylinder, p0: typing.Any, start: typing.SupportsInt | typing.SupportsIndex = 0, first_waypoint: typing.Any = None) -> Reproduction:
    """
    Reproduce a trajectory inside the GC (Eq. 3-5).
    
    Parameters
    ----------
    gc : GeneralizedCylinder
    p0 : (3,) array
        Start point; projected onto the plane of section ``start`` (row 0 of the result).
    start : int
        Section to start from.
    first_waypoint : (3,) array, optional
        The paper's vertex case: used on section start + 1 and η is taken from it; row 0 is p0.
    
    Returns
    -------
    Reproduction
        ``positions`` (n - start, 3), ``similarity_ratio`` η, ``start_section``.
    """
def resample(demo: Demonstration, n: typing.SupportsInt | typing.SupportsIndex = 1500, keypoints: typing.Any = None, angle_scale: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> Demonstration:
    """
    Resamples to n samples uniformly by arc length in pose space (metres + angle_scale metres per
    radian, so a pure rotation is not collapsed), keeping the key points as samples; positions and
    time linear, orientations by slerp.
    
    Parameters
    ----------
    demo : gco.Demonstration
    n : int, default 1500
    keypoints : sequence of int, optional
        Sample indices to keep (e.g. from ``rdp_keypoints``); ends are always kept.
    angle_scale : float, default 0.1
    
    Raises
    ------
    ValueError
        n outside [2, 10^6], n smaller than the number of key points, a key point out of range,
        non-integer key points, negative angle_scale.
    """
def slice_fits(chord: typing.SupportsFloat | typing.SupportsIndex, width: typing.SupportsFloat | typing.SupportsIndex, twist: typing.SupportsFloat | typing.SupportsIndex, opening: typing.Any) -> bool:
    """
    True when a slice chord x width, twisted by ``twist`` (rad) from the opening's first axis, fits
    the opening (along that axis, across it): chord cos + width sin <= opening[0] and
    chord sin + width cos <= opening[1].
    """
def slice_width(thickness: typing.SupportsFloat | typing.SupportsIndex, tilt: typing.SupportsFloat | typing.SupportsIndex, layer: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Width (m) of a tilted tile's slice through a horizontal layer of height ``layer``:
    thickness / sin(tilt) + layer / tan(tilt). ValueError unless 0 < tilt <= pi/2.
    """
def smooth(demo: Demonstration, max_period: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Smoothed:
    """
    Whittaker smoothing of positions and orientations, strength by GCV (see the C++ doc).
    """
def time_parameterize(q: typing.Any, velocity_limits: typing.Any, acceleration_limits: typing.Any, velocity_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Times for a joint path so no joint exceeds its velocity or acceleration limit.
    
    Constant joint velocity between waypoints, starting and ending at rest; velocity_scale in (0, 1]
    slows the motion uniformly (velocities x s, accelerations x s^2).
    
    Parameters
    ----------
    q : (N, dof) joint path, 1 <= N <= 10^6, dof >= 1
    velocity_limits, acceleration_limits : (dof,) positive
    velocity_scale : float in (0, 1]
    
    Returns
    -------
    (N,) times in seconds, t[0] = 0, non-decreasing
    """
def timed_trajectory(q: typing.Any, velocity_limits: typing.Any, acceleration_limits: typing.Any, velocity_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Trajectory:
    """
    time_parameterize with the velocity and acceleration at every waypoint (gco.Trajectory).
    
    The velocity at a waypoint is the time-weighted mean of its two segments' velocities (zero at
    both ends), the acceleration their difference over the half segments around it: within
    velocity_limits and acceleration_limits (x velocity_scale, x velocity_scale^2).
    """
def translate_to_target(demonstrations: AlignedSet, target: typing.Any) -> AlignedSet:
    """
    Every demonstration translated so that its last position is `target` (3,).
    """
def volumetric_difference(desired: OrientedBox, placed: OrientedBox) -> float:
    """
    The paper's placement metric: volume(desired) − volume(desired ∩ placed), in m³.
    
    0 for a perfect placement, ``desired.volume()`` when the boxes do not overlap.
    """
def volumetric_threshold(tile_size: typing.Any) -> float:
    """
    Success threshold for a tile of these edge lengths (m³): largest side × smallest side × 0.005 m.
    
    The paper's 60 cm × 1 cm × 0.5 cm = 30 cm³ rule, i.e. the volume a 5 mm lateral shift uncovers.
    """
__version__: str = '0.1.0'
