// A `model!` without a model is reported at the macro call.

model_dsl::model! {
    fn helper(x) { x }
}

fn main() {}
