// A range bound that is a parameter, not a const, is reported on the bound, naming what it is
// and how to make it a const.

model_dsl::model! {
    pub model Chain {
        params { k[1..=2], n }
        states { x[1..=2] }
        for i in 1..=n {
            der(x[i]) == -k[i] * n * x[i];
        }
    }
}

fn main() {}
