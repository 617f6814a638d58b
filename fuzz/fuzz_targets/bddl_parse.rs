//! Feeds arbitrary UTF-8 to the BDDL parser. Whatever parses must print, parse again to an equal
//! problem, print to the same text, and validate without panicking.

#![no_main]

use cerebra_bddl::{CategoryRole, Vocabulary, parse, print, validate};
use libfuzzer_sys::fuzz_target;

/// Knows a few categories, so that validation walks both its known and unknown paths.
struct Vocab;

impl Vocabulary for Vocab {
    fn role(&self, category: &str) -> Option<CategoryRole> {
        match category {
            "table" | "kitchen_table" | "floor" => Some(CategoryRole::Workspace),
            "plate" | "akita_black_bowl" | "wooden_cabinet" | "flat_stove" => {
                Some(CategoryRole::Model)
            }
            _ => None,
        }
    }

    fn sites(&self, category: &str) -> Option<Vec<String>> {
        match category {
            "wooden_cabinet" => Some(vec!["top_region".into(), "top_side".into()]),
            "flat_stove" => Some(vec!["cook_region".into()]),
            "plate" | "akita_black_bowl" => Some(Vec::new()),
            _ => None,
        }
    }

    fn suggest(&self, category: &str) -> Vec<String> {
        cerebra_bddl::did_you_mean(category, ["plate", "akita_black_bowl", "wooden_cabinet"])
            .map(str::to_string)
            .into_iter()
            .collect()
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(problem) = parse(src) else {
        return;
    };
    let text = print(&problem);
    let again = match parse(&text) {
        Ok(p) => p,
        Err(e) => panic!("printed text does not parse: {e}\n{text}"),
    };
    assert_eq!(again, problem, "reparsed problem differs\n{text}");
    assert_eq!(print(&again), text, "printing is not a fixed point");
    for d in validate(&problem, &Vocab) {
        let _ = d.render("fuzz.bddl", Some(src));
    }
});
