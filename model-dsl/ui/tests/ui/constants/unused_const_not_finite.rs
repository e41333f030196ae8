// A `const` that no equation uses is still evaluated: `1 / 0` is reported.

model_dsl::model! {
    pub model UnusedConst {
        const z = 1 / 0;
        states { x }

        der(x) == -x;
    }
}

fn main() {}
