//! What a validator needs to know about categories, supplied by the asset catalog.

/// The role a category plays in a LIBERO scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum CategoryRole {
    /// A workspace the scene is built on (`main_table`/`table`, `kitchen_table`, `living_room_table`,
    /// `study_table`, `coffee_table`, `floor`): regions targeting it become placement zones.
    Workspace,
    /// Anything else that has an MJCF model (it may appear under `:objects` or `:fixtures`).
    Model,
}

/// Category knowledge for [`crate::validate`]; implemented by the asset catalog.
///
/// Names are lower-case, as BDDL is case-insensitive.
pub trait Vocabulary {
    /// The role of `category`, or `None` when the catalog does not know it.
    fn role(&self, category: &str) -> Option<CategoryRole>;

    /// The region sites (names before the `"{instance}_"` prefix, e.g. `top_region`, `cook_region`)
    /// that an instance of `category` provides. `None` when unknown; empty when it has none.
    fn sites(&self, category: &str) -> Option<Vec<String>>;

    /// Close matches for an unknown category, best first, for "did you mean" hints.
    fn suggest(&self, category: &str) -> Vec<String> {
        let _ = category;
        Vec::new()
    }
}
