// A `let` inside a `for` that is not indexed would be defined once per index: the fix is to
// index it.

model_dsl::model! {
    pub model Chain {
        const N = 2;
        params { k[1..=N] }
        states { x[1..=N] }
        for i in 1..=N {
            let F = -k[i] * x[i];
            der(x[i]) == F;
        }
    }
}

fn main() {}
