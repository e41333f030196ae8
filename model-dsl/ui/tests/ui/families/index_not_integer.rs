// An index whose value is not an integer (`N / 2` with N = 3) is reported on the index, with
// the fix: indices are integer const expressions.

model_dsl::model! {
    pub model Chain {
        const N = 3;
        params { k[1..=N] }
        states { x }
        der(x) == -k[N / 2] * x;
    }
}

fn main() {}
