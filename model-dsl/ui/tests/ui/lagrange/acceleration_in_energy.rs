// An energy that contains an acceleration (`der(der(x))`) is reported at the `der` call.

model_dsl::model! {
    pub model Cart {
        params { m, F }
        coordinates { x }
        kinetic 1/2 * m * der(x)^2 + m * x * der(der(x));
        virtual_work F * delta(x);
    }
}

fn main() {}
