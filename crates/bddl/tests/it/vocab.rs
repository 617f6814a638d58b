//! A small vocabulary of the categories the 130 LIBERO tasks use (from LIBERO's object registry),
//! with the region sites of the articulated and container models.

use cerebra_bddl::{CategoryRole, Vocabulary, did_you_mean};

const WORKSPACES: &[&str] = &[
    "table",
    "main_table",
    "kitchen_table",
    "living_room_table",
    "study_table",
    "coffee_table",
    "floor",
];

const MODELS: &[&str] = &[
    // HOPE groceries.
    "alphabet_soup",
    "bbq_sauce",
    "butter",
    "chocolate_pudding",
    "cookies",
    "cream_cheese",
    "ketchup",
    "macaroni_and_cheese",
    "milk",
    "orange_juice",
    "popcorn",
    "salad_dressing",
    "new_salad_dressing",
    "tomato_sauce",
    // Google scanned objects.
    "akita_black_bowl",
    "white_bowl",
    "plate",
    "basket",
    "chefmate_8_frypan",
    "glazed_rim_porcelain_ramekin",
    "rack",
    // Turbosquid models.
    "wooden_tray",
    "white_storage_box",
    "wooden_shelf",
    "wooden_two_layer_shelf",
    "wine_rack",
    "wine_bottle",
    "dining_set_group",
    "bowl_drainer",
    "moka_pot",
    "black_book",
    "yellow_book",
    "red_coffee_mug",
    "desk_caddy",
    "porcelain_mug",
    "white_yellow_mug",
    // Articulated objects.
    "microwave",
    "slide_cabinet",
    "window",
    "faucet",
    "basin_faucet",
    "short_cabinet",
    "short_fridge",
    "wooden_cabinet",
    "white_cabinet",
    "flat_stove",
];

/// Knows the LIBERO categories and their region sites.
pub struct TestVocab;

impl Vocabulary for TestVocab {
    fn role(&self, category: &str) -> Option<CategoryRole> {
        if WORKSPACES.contains(&category) {
            Some(CategoryRole::Workspace)
        } else if MODELS.contains(&category) {
            Some(CategoryRole::Model)
        } else {
            None
        }
    }

    fn sites(&self, category: &str) -> Option<Vec<String>> {
        let sites: &[&str] = match category {
            "wooden_cabinet" | "white_cabinet" | "wooden_shelf" => {
                &["top_side", "top_region", "middle_region", "bottom_region"]
            }
            "flat_stove" => &["cook_region", "burner"],
            "microwave" => &["top_side", "heating_region"],
            "basket" | "wooden_tray" => &["contain_region"],
            "desk_caddy" => &[
                "left_contain_region",
                "right_contain_region",
                "back_contain_region",
                "front_contain_region",
            ],
            "wine_rack" => &["top_region"],
            "wooden_two_layer_shelf" => &["top_side", "top_region", "bottom_region"],
            "short_fridge" => &["upper_region", "middle_region", "lower_region"],
            "short_cabinet" => &["top_region", "middle_region", "bottom_region"],
            "bowl_drainer" => &["left_region", "right_region"],
            "white_storage_box" => &["top_side", "bottom_side", "left_side", "right_side"],
            c if MODELS.contains(&c) || WORKSPACES.contains(&c) => &[],
            _ => return None,
        };
        Some(sites.iter().map(|s| s.to_string()).collect())
    }

    fn suggest(&self, category: &str) -> Vec<String> {
        did_you_mean(category, MODELS.iter().chain(WORKSPACES).copied())
            .map(str::to_string)
            .into_iter()
            .collect()
    }
}
