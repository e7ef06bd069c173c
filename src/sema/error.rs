//! The diagnostics of semantic analysis (`pwac::sema::…`): names, kinds, constant arithmetic,
//! affine forms and their shapes, dynamics, bounds, specs and settings.

use super::expand::LtlIssue;
use crate::diagnostics::Span;
use miette::Diagnostic;

/// A semantic error.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Diagnostic)]
pub enum SemaError {
    /// A name that is not declared.
    #[error("unknown {what} `{name}`")]
    #[diagnostic(code(pwac::sema::unknown_name))]
    UnknownName {
        /// What kind of thing was expected.
        what: &'static str,
        /// The name.
        name: String,
        /// The use.
        #[label("not declared")]
        span: Span,
        /// Did you mean …?
        #[help]
        help: String,
    },
    /// A name declared twice in one scope.
    #[error("`{name}` is declared twice")]
    #[diagnostic(code(pwac::sema::duplicate_name), help("rename one of them"))]
    Duplicate {
        /// The name.
        name: String,
        /// The second declaration.
        #[label("declared again here")]
        span: Span,
        /// The first declaration.
        #[label("first declared here")]
        first: Span,
    },
    /// A name of the wrong kind where a value is needed.
    #[error("`{name}` is a {kind}, not a value")]
    #[diagnostic(code(pwac::sema::not_a_value))]
    NotAValue {
        /// The name.
        name: String,
        /// What it is.
        kind: &'static str,
        /// The use.
        #[label("used as a number")]
        span: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// A proposition that is not a region of the system.
    #[error("`{name}` is a {kind}, not a region of `{system}`")]
    #[diagnostic(
        code(pwac::sema::not_a_region),
        help("specs talk about regions: declare `region {name} = {{ … }};` in `{system}`, or use a region's name")
    )]
    NotARegion {
        /// The name.
        name: String,
        /// What it is.
        kind: &'static str,
        /// The system.
        system: String,
        /// The use.
        #[label("not a region")]
        span: Span,
    },
    /// A name of the wrong kind where a region is needed (a mode domain, a union).
    #[error("`{name}` is a {kind}, not a region")]
    #[diagnostic(
        code(pwac::sema::expected_region),
        help("write a region's name or an inline set `{{ x1 <= 1, … }}`")
    )]
    ExpectedRegion {
        /// The name.
        name: String,
        /// What it is.
        kind: &'static str,
        /// The use.
        #[label("expected a region")]
        span: Span,
    },
    /// A spec or settings block for a name that is not a system.
    #[error("`{name}` is not a system")]
    #[diagnostic(code(pwac::sema::unknown_system))]
    UnknownSystem {
        /// The name.
        name: String,
        /// The use.
        #[label("no system of this name")]
        span: Span,
        /// Did you mean …?
        #[help]
        help: String,
    },
    /// A variable where only constants are allowed.
    #[error("{what} must be constant, but it mentions `{name}`")]
    #[diagnostic(
        code(pwac::sema::not_constant),
        help("use numbers, `const`s and arithmetic here")
    )]
    NotConstant {
        /// The context.
        what: &'static str,
        /// The variable.
        name: String,
        /// The use.
        #[label("a variable")]
        span: Span,
    },
    /// An input variable in a state region.
    #[error("input `{name}` in {what}")]
    #[diagnostic(
        code(pwac::sema::input_in_region),
        help("regions and the state set constrain state variables only; constrain inputs in the `input … where {{ … }}` clause")
    )]
    InputInRegion {
        /// The variable.
        name: String,
        /// The context.
        what: &'static str,
        /// The use.
        #[label("an input variable")]
        span: Span,
    },
    /// A disturbance variable where only state variables may appear.
    #[error("disturbance `{name}` in {what}")]
    #[diagnostic(
        code(pwac::sema::disturbance_in_region),
        help(
            "a disturbance is chosen by the environment at every step and has no place in a set \
             of states; it may appear only in dynamics (`x' = A x + B u + E w + f`, or a term \
             such as `0.1 {name}`)"
        )
    )]
    DisturbanceInRegion {
        /// The variable.
        name: String,
        /// The context.
        what: &'static str,
        /// The use.
        #[label("a disturbance variable")]
        span: Span,
    },
    /// A state or input variable in the disturbance set.
    #[error("`{name}` in the disturbance set W")]
    #[diagnostic(
        code(pwac::sema::variable_in_disturbance_set),
        help(
            "W is a fixed set of disturbances: its constraints may mention disturbance \
             variables and constants only"
        )
    )]
    VariableInDisturbanceSet {
        /// The variable.
        name: String,
        /// The use.
        #[label("not a disturbance variable")]
        span: Span,
    },
    /// A state variable in the input set.
    #[error("state variable `{name}` in the input set")]
    #[diagnostic(
        code(pwac::sema::state_in_input_set),
        help("the input set U must not depend on the state; constrain inputs by inputs only")
    )]
    StateInInputSet {
        /// The variable.
        name: String,
        /// The use.
        #[label("a state variable")]
        span: Span,
    },
    /// A product or quotient of variables, or a variable in a power.
    #[error("non-affine term")]
    #[diagnostic(code(pwac::sema::non_affine))]
    NonAffine {
        /// The term.
        #[label("{note}")]
        span: Span,
        /// What is wrong.
        note: String,
        /// Advice.
        #[help]
        help: String,
    },
    /// A matrix product with mismatched inner dimensions.
    #[error("cannot multiply {left} by {right}")]
    #[diagnostic(code(pwac::sema::matrix_shape))]
    MatrixShape {
        /// The left operand's shape in words.
        left: String,
        /// The right operand's shape in words.
        right: String,
        /// The left operand.
        #[label("{left}")]
        span: Span,
        /// The right operand.
        #[label("{right}")]
        other: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// A sum of operands of different shapes.
    #[error("cannot add {left} and {right}")]
    #[diagnostic(code(pwac::sema::shape_mismatch))]
    ShapeMismatch {
        /// The left operand's shape in words.
        left: String,
        /// The right operand's shape in words.
        right: String,
        /// The left operand.
        #[label("{left}")]
        span: Span,
        /// The right operand.
        #[label("{right}")]
        other: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// A right-hand side of the wrong size.
    #[error("the right-hand side of `{target}'` has {found} rows, expected {expected}")]
    #[diagnostic(code(pwac::sema::dynamics_shape))]
    DynamicsShape {
        /// The primed name.
        target: String,
        /// Rows given.
        found: usize,
        /// Rows needed.
        expected: usize,
        /// The right-hand side.
        #[label("{found} rows")]
        span: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// A matrix or vector where a scalar is needed.
    #[error("expected a scalar, found {found}")]
    #[diagnostic(code(pwac::sema::not_scalar))]
    NotScalar {
        /// The shape found.
        found: String,
        /// The operand.
        #[label("{found}")]
        span: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// A matrix literal without elements.
    #[error("empty matrix")]
    #[diagnostic(
        code(pwac::sema::empty_matrix),
        help("write at least one element: `[1 0; 0 1]`")
    )]
    EmptyMatrix {
        /// The literal.
        #[label("no elements")]
        span: Span,
    },
    /// Rows of different lengths.
    #[error("matrix rows have different lengths ({first} and {found})")]
    #[diagnostic(
        code(pwac::sema::ragged_matrix),
        help("every row of a matrix needs the same number of elements; rows are separated by `;`, elements by spaces or commas, and an element is a signed product: `[1 -k]` and `[1-k]` both have two elements, `[(1 - k) k]` has two, `[k (1 - k)]` has two as `[2 (1 - k)]` does")
    )]
    RaggedMatrix {
        /// Length of the first row.
        first: usize,
        /// Length of this row.
        found: usize,
        /// The offending row.
        #[label("this row has {found} elements")]
        span: Span,
        /// The first row's and its elements as read, one label each.
        #[label(collection)]
        elements: Vec<miette::LabeledSpan>,
    },
    /// A number that overflows or an operation without a real result.
    #[error("{what} is not a finite number")]
    #[diagnostic(
        code(pwac::sema::non_finite),
        help(
            "numbers must be finite reals; check for overflow (`1e400`) or an undefined operation"
        )
    )]
    NonFinite {
        /// What.
        what: &'static str,
        /// Where.
        #[label("not finite")]
        span: Span,
    },
    /// Division by zero.
    #[error("division by zero")]
    #[diagnostic(code(pwac::sema::division_by_zero), help("the divisor evaluates to 0"))]
    DivisionByZero {
        /// The divisor.
        #[label("this is 0")]
        span: Span,
    },
    /// A file that declares nothing.
    #[error("the file declares nothing (it is empty or holds only comments)")]
    #[diagnostic(
        code(pwac::sema::empty_file),
        help(
            "declare a system: `system S {{ state p in [0, 1]; mode m on {{ p <= 1 }} {{ p' = 0.5 p; }} }}` \
             (docs/language.md is the reference)"
        )
    )]
    EmptyFile {
        /// The start of the file.
        #[label("nothing here")]
        span: Span,
    },
    /// A call of an unknown function.
    #[error("unknown function `{name}`")]
    #[diagnostic(code(pwac::sema::unknown_function))]
    UnknownFunction {
        /// The name.
        name: String,
        /// The call.
        #[label("not a function")]
        span: Span,
        /// Did you mean …?
        #[help]
        help: String,
    },
    /// A function called with the wrong number of arguments.
    #[error("`{name}` takes {expected} argument(s), {found} given")]
    #[diagnostic(code(pwac::sema::function_arity), help("call it as `{name}({sig})`"))]
    FunctionArity {
        /// The function.
        name: String,
        /// Parameters.
        expected: usize,
        /// Arguments.
        found: usize,
        /// Its signature.
        sig: &'static str,
        /// The call.
        #[label("called here")]
        span: Span,
    },
    /// `x1' = …` twice.
    #[error("`{name}'` is defined twice in mode `{mode}`")]
    #[diagnostic(
        code(pwac::sema::primed_twice),
        help("give each state variable exactly one equation")
    )]
    PrimedTwice {
        /// The variable.
        name: String,
        /// The mode.
        mode: String,
        /// The second equation.
        #[label("defined again here")]
        span: Span,
        /// The first.
        #[label("first defined here")]
        first: Span,
    },
    /// A state variable without an equation.
    #[error("mode `{mode}` has no equation for {names}")]
    #[diagnostic(code(pwac::sema::missing_dynamics))]
    MissingDynamics {
        /// The mode.
        mode: String,
        /// The variables, in words.
        names: String,
        /// The mode's body.
        #[label("incomplete dynamics")]
        span: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// Vector and per-variable equations mixed.
    #[error("mode `{mode}` mixes the vector form `x' = …` with per-variable equations")]
    #[diagnostic(
        code(pwac::sema::mixed_dynamics),
        help("write either one `x' = A x + B u + f;` or one `xi' = …;` per state variable")
    )]
    MixedDynamics {
        /// The mode.
        mode: String,
        /// The vector equation.
        #[label("vector form")]
        span: Span,
    },
    /// An input primed.
    #[error("`{name}` is an input; only state variables have dynamics")]
    #[diagnostic(
        code(pwac::sema::primed_input),
        help("inputs are chosen by the controller; write equations for the state variables")
    )]
    PrimedInput {
        /// The input.
        name: String,
        /// The equation's target.
        #[label("an input")]
        span: Span,
    },
    /// `in [hi, lo]`.
    #[error("empty bounds `[{lo}, {hi}]` for `{name}`")]
    #[diagnostic(code(pwac::sema::empty_bounds))]
    EmptyBounds {
        /// The variable.
        name: String,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
        /// The interval.
        #[label("{note}")]
        span: Span,
        /// What is wrong.
        note: String,
        /// Advice.
        #[help]
        help: String,
    },
    /// A state or input variable without bounds and without a `where` clause.
    #[error("{what} `{name}` is unbounded")]
    #[diagnostic(code(pwac::sema::unbounded_variable))]
    UnboundedVariable {
        /// `state variable` / `input`.
        what: &'static str,
        /// The variable.
        name: String,
        /// Its declaration.
        #[label("no bounds")]
        span: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// A system without `state`.
    #[error("system `{name}` declares no state variables")]
    #[diagnostic(
        code(pwac::sema::missing_state),
        help("add `state x1 in [lo, hi], …;` to the system")
    )]
    MissingState {
        /// The system.
        name: String,
        /// The system's name.
        #[label("no `state` declaration")]
        span: Span,
    },
    /// Two `state` (or `input`) declarations.
    #[error("second `{kw}` declaration in system `{system}`")]
    #[diagnostic(
        code(pwac::sema::duplicate_declaration),
        help("declare all {kw} variables in one `{kw}` line, separated by commas")
    )]
    DuplicateDeclaration {
        /// `state` / `input`.
        kw: &'static str,
        /// The system.
        system: String,
        /// The second one.
        #[label("second declaration")]
        span: Span,
        /// The first one.
        #[label("first declaration")]
        first: Span,
    },
    /// A sampling period that is not a positive finite number.
    #[error("the sampling period `{name}` is {value}")]
    #[diagnostic(
        code(pwac::sema::bad_sample),
        help("continuous-time modes are sampled every `{name}` time units: give a positive, finite period such as `sample {name} = 0.5;`")
    )]
    BadSample {
        /// The period's name.
        name: String,
        /// Its value.
        value: f64,
        /// The value.
        #[label("must be positive and finite")]
        span: Span,
    },
    /// A continuous-time mode in a system without a sampling period.
    #[error("mode `{mode}` is in continuous time but system `{system}` has no sampling period")]
    #[diagnostic(
        code(pwac::sema::missing_sample),
        help("declare the period in the system, e.g. `sample tau = 0.5;`, or write the next state `x1' = …` instead of `dx1/dt = …`")
    )]
    MissingSample {
        /// The mode.
        mode: String,
        /// The system.
        system: String,
        /// The first derivative equation.
        #[label("a derivative")]
        span: Span,
    },
    /// A mode that mixes next-state and derivative equations.
    #[error("mode `{mode}` mixes `x'` and `dx/dt` equations")]
    #[diagnostic(
        code(pwac::sema::mixed_time),
        help("a mode is either discrete (`x1' = …`, the next state) or continuous (`dx1/dt = …`, sampled by `sample`): write all its equations in one form")
    )]
    MixedTime {
        /// The mode.
        mode: String,
        /// An equation of the other form.
        #[label("this equation")]
        span: Span,
        /// The first equation.
        #[label("the first one is of the other form")]
        first: Span,
    },
    /// `<` or `>`.
    #[error("strict inequality `{op}`")]
    #[diagnostic(
        code(pwac::sema::strict_inequality),
        help("sets are closed polytopes: write `{fix}`")
    )]
    StrictInequality {
        /// The operator.
        op: &'static str,
        /// Its replacement.
        fix: &'static str,
        /// The operator.
        #[label("not allowed")]
        span: Span,
    },
    /// `==`.
    #[error("equality constraint")]
    #[diagnostic(
        code(pwac::sema::equality_constraint),
        help("an equality makes the set flat (no volume); write two inequalities if you really mean a slab: `a <= e <= b`")
    )]
    EqualityConstraint {
        /// The operator.
        #[label("not allowed in a set")]
        span: Span,
    },
    /// `a <= b >= c`.
    #[error("chained comparison mixes `<=` and `>=`")]
    #[diagnostic(
        code(pwac::sema::mixed_chain),
        help("a chain reads `lo <= e <= hi`; separate unrelated constraints with `,`")
    )]
    MixedChain {
        /// The first operator.
        #[label("this way")]
        span: Span,
        /// The other one.
        #[label("the other way")]
        other: Span,
    },
    /// A constraint that mentions no variable.
    #[error("constraint does not mention any variable")]
    #[diagnostic(code(pwac::sema::constant_constraint))]
    ConstantConstraint {
        /// The constraint.
        #[label("{note}")]
        span: Span,
        /// Whether it holds.
        note: String,
        /// Advice.
        #[help]
        help: String,
    },
    /// A mode on a union of several pieces.
    #[error("the domain of mode `{mode}` is a union of {pieces} pieces")]
    #[diagnostic(
        code(pwac::sema::mode_domain_union),
        help(
            "a mode's domain must be convex: declare one mode per piece (with the same dynamics)"
        )
    )]
    ModeDomainUnion {
        /// The mode.
        mode: String,
        /// Pieces.
        pieces: usize,
        /// The domain.
        #[label("not convex")]
        span: Span,
    },
    /// `runs { }`.
    #[error("spec `{name}` has no runs")]
    #[diagnostic(
        code(pwac::sema::empty_runs),
        help("write at least one run: `runs {{ A -> B; }}`")
    )]
    EmptyRuns {
        /// The spec.
        name: String,
        /// The body.
        #[label("empty")]
        span: Span,
    },
    /// An unknown setting.
    #[error("unknown setting `{name}` in `{block}`")]
    #[diagnostic(code(pwac::sema::unknown_setting))]
    UnknownSetting {
        /// The name.
        name: String,
        /// The block.
        block: &'static str,
        /// The use.
        #[label("not a setting")]
        span: Span,
        /// Did you mean …?
        #[help]
        help: String,
    },
    /// A setting with a bad value.
    #[error("invalid value for `{name}`")]
    #[diagnostic(code(pwac::sema::bad_setting))]
    BadSetting {
        /// The setting.
        name: String,
        /// The value.
        #[label("{note}")]
        span: Span,
        /// What is wrong.
        note: String,
        /// The expected form.
        #[help]
        help: String,
    },
    /// A setting given twice.
    #[error("`{name}` is set twice")]
    #[diagnostic(code(pwac::sema::duplicate_setting), help("keep one of them"))]
    DuplicateSetting {
        /// The setting.
        name: String,
        /// The second one.
        #[label("set again here")]
        span: Span,
        /// The first one.
        #[label("first set here")]
        first: Span,
    },
    /// Two settings blocks for one system.
    #[error("second `{kw}` block for system `{system}`")]
    #[diagnostic(code(pwac::sema::duplicate_block), help("merge the two blocks"))]
    DuplicateBlock {
        /// `abstraction` / `controller`.
        kw: &'static str,
        /// The system.
        system: String,
        /// The second block.
        #[label("second block")]
        span: Span,
        /// The first block.
        #[label("first block")]
        first: Span,
    },
    /// `refine` with `order` or `precision`.
    #[error("`refine` and `{other_name}` both given")]
    #[diagnostic(
        code(pwac::sema::refine_with_order),
        help(
            "`refine` grows the cover cell by cell instead of building an order: keep one of them"
        )
    )]
    RefineWithOrder {
        /// `refine`.
        #[label("refine")]
        span: Span,
        /// `order` or `precision`.
        other_name: String,
        /// Where.
        #[label("{other_name}")]
        other: Span,
    },
    /// `order` and `precision` together.
    #[error("`order` and `precision` both given")]
    #[diagnostic(
        code(pwac::sema::conflicting_settings),
        help("`precision` picks the order itself: keep one of them")
    )]
    ConflictingSettings {
        /// `order`.
        #[label("order")]
        span: Span,
        /// `precision`.
        #[label("precision")]
        other: Span,
    },
    /// `use` of something that does not exist.
    #[error("unknown module `{path}`")]
    #[diagnostic(code(pwac::sema::unknown_module))]
    UnknownModule {
        /// The path as written.
        path: String,
        /// The path.
        #[label("not found")]
        span: Span,
        /// The modules available.
        #[help]
        help: String,
    },
    /// A name that the LTL syntax reserves.
    #[error("`{name}` is reserved")]
    #[diagnostic(
        code(pwac::sema::reserved_name),
        help("single letters `X F G U R W M` and `true`/`false` are LTL operators; choose another name")
    )]
    ReservedName {
        /// The name.
        name: String,
        /// Where it is declared.
        #[label("reserved word")]
        span: Span,
    },
    /// A problem of a spec formula.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Ltl(#[from] LtlIssue),
}
