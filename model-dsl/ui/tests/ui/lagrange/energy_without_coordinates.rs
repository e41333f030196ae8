// An energy statement in a model without `coordinates` is reported on its keyword.

model_dsl::model! {
    pub model Cart {
        params { m, k }
        states { x }
        kinetic 1/2 * m * x^2;
        der(x) == -k * x;
    }
}

fn main() {}
