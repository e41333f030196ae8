//! Model names: the snake-case form of a model's type name used on the command line and in
//! file names.

use ctc_runtime::Model;

/// The model's snake-case name as used on the command line and in file names
/// (`"EstmPrinted"` → `"estm_printed"`, `"TrailerEx14"` → `"trailer_ex14"`).
pub fn snake_name(model: &dyn Model) -> String {
    snake_case(model.info().name)
}

/// `"EstmPrinted"` → `"estm_printed"`: an underscore before every upper-case letter but the
/// first, all lower case.
pub(crate) fn snake_case(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 4);
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::snake_case;

    #[test]
    fn snake_case_splits_at_capitals() {
        assert_eq!(snake_case("EstmPrinted"), "estm_printed");
        assert_eq!(snake_case("TrailerEx14"), "trailer_ex14");
        assert_eq!(snake_case("Estm"), "estm");
    }
}
